mkpose_module(util
  SOURCES options.cc stats.cc log.cc interrupt.cc
  DEPS Eigen3::Eigen)
