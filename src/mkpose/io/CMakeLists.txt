mkpose_module(io
  SOURCES sequence.cc yaml.cc pnm.cc png.cc kinect.cc recording.cc vicon.cc pcd.cc
  DEPS mkpose_geometry opencv_core opencv_imgproc yaml-cpp PNG::PNG)

# The io tests (and the benchmark) cross-check against the libraries' own versions (OpenCV's
# projectPoints/undistortPoints, its PNG reader, PCL's PCD reader and writer) without making
# mkpose_io depend on them: linked to the test executable only, once
# tests/CMakeLists.txt has created it (deferred to the end of the top level).
function(mkpose_io_test_references)
  if(TARGET mkpose_io_bench)
    target_link_libraries(mkpose_io_bench PRIVATE opencv_calib3d)
  endif()
  if(NOT TARGET mkpose_io_tests)
    return()
  endif()
  target_link_libraries(mkpose_io_tests PRIVATE opencv_calib3d opencv_imgcodecs)
  # The two shared libraries directly: PCLConfig.cmake would drag in VTK.
  find_library(MKPOSE_PCL_IO_LIBRARY NAMES pcl_io)
  find_library(MKPOSE_PCL_COMMON_LIBRARY NAMES pcl_common)
  find_path(MKPOSE_PCL_INCLUDE_DIR pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.13)
  if(MKPOSE_PCL_IO_LIBRARY AND MKPOSE_PCL_COMMON_LIBRARY AND MKPOSE_PCL_INCLUDE_DIR)
    target_link_libraries(mkpose_io_tests PRIVATE ${MKPOSE_PCL_IO_LIBRARY}
                          ${MKPOSE_PCL_COMMON_LIBRARY})
    target_include_directories(mkpose_io_tests PRIVATE ${MKPOSE_PCL_INCLUDE_DIR})
    target_compile_definitions(mkpose_io_tests PRIVATE MKPOSE_HAVE_PCL_IO=1)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL mkpose_io_test_references)
