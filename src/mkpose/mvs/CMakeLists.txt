mkpose_module(mvs SOURCES label.cc flow.cc vote.cc hands.cc refine.cc mvs.cc DEPS mkpose_geodesic
                  opencv_core opencv_imgproc opencv_video Threads::Threads)
