cmake_minimum_required(VERSION 3.25)
project(mkpose VERSION 0.1.0 LANGUAGES CXX)

# Release by default: mkpose is a benchmarking tool, debug builds mislead.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MKPOSE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MKPOSE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(MKPOSE_BUILD_BENCH "Build the Google Benchmark targets" ON)
# Which modules to build; the sanitizer and fuzz builds only need io and below.
set(MKPOSE_MODULES "util;geometry;io;synth;cloud;geodesic;skeleton;mvs;pipeline;eval;exe"
    CACHE STRING "Modules to build, in dependency order")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
add_compile_definitions(MKPOSE_VERSION_STRING="${PROJECT_VERSION}")
if(MKPOSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video)
find_package(Threads REQUIRED)
# PNG pictures (io/png.cc); OpenCV's imgcodecs only as the tests' reference reader.
find_package(PNG REQUIRED)
# The YAML reader (io/yaml.cc); the files are still written with OpenCV.
find_package(yaml-cpp 0.6 REQUIRED)
if("cloud" IN_LIST MKPOSE_MODULES OR "synth" IN_LIST MKPOSE_MODULES)
  find_package(PCL 1.13 REQUIRED COMPONENTS common io filters search kdtree segmentation surface)
endif()
if("skeleton" IN_LIST MKPOSE_MODULES)
  find_package(Ceres REQUIRED)
endif()
find_package(GTest REQUIRED)

# mkpose_module(NAME SOURCES ... DEPS ...): one static library per stage group.
function(mkpose_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(mkpose_${name} STATIC ${M_SOURCES})
  target_include_directories(mkpose_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mkpose_${name} PUBLIC ${M_DEPS})
endfunction()

foreach(module IN LISTS MKPOSE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/mkpose/${module}/CMakeLists.txt)
    add_subdirectory(src/mkpose/${module})
  endif()
endforeach()

enable_testing()
include(GoogleTest)
add_subdirectory(tests)
if(MKPOSE_BUILD_BENCH AND NOT MKPOSE_SANITIZE AND NOT MKPOSE_FUZZ)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(MKPOSE_FUZZ)
  add_subdirectory(fuzz)
endif()
