# The front end (DESIGN.md: background, foreground, downsample, cluster, blobs).
# PCL stays inside the .cc files: its voxel grid, clustering and convex hull are
# the references that the faster own versions are tested and benchmarked against.
# The stages use only io's headers (KinectCalibration); io's library is linked
# when it is built, for the tests that compare with its DepthProjector.
#
# PCL's segmentation target carries VTK in its link interface, whose MPI
# dependency fails to configure here: that shared library is linked by file.
# The convex hull is PCL's template compiled in blobs.cc on qhull (libqhull_r)
# instead of libpcl_surface, which would load VTK at every start.
find_library(MKPOSE_PCL_SEGMENTATION_LIBRARY NAMES pcl_segmentation REQUIRED)
find_library(MKPOSE_QHULL_LIBRARY NAMES qhull_r REQUIRED)
set(cloud_deps mkpose_geometry mkpose_util pcl_common pcl_filters pcl_search pcl_kdtree
    ${MKPOSE_PCL_SEGMENTATION_LIBRARY} ${MKPOSE_QHULL_LIBRARY})
if(TARGET mkpose_io)
  list(PREPEND cloud_deps mkpose_io)
endif()
mkpose_module(cloud
  SOURCES point_cloud.cc background.cc foreground.cc voxel.cc cluster.cc blobs.cc
  DEPS ${cloud_deps})
target_include_directories(mkpose_cloud PRIVATE ${PCL_INCLUDE_DIRS})

# The acceptance tests run the front end on synthetic sequences: the cloud
# test executable (created by tests/CMakeLists.txt, after this file) also links
# the generator, when it is built. Deferred to the end of the top level.
function(mkpose_cloud_test_synth)
  if(TARGET mkpose_cloud_tests AND TARGET mkpose_synth)
    target_link_libraries(mkpose_cloud_tests PRIVATE mkpose_synth)
    target_compile_definitions(mkpose_cloud_tests PRIVATE MKPOSE_HAVE_SYNTH=1)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL mkpose_cloud_test_synth)
