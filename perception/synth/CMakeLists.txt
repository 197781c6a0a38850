# digfleet_synth: the synthetic hyper-range gesture video generator. Depends on no other module.
add_library(digfleet_synth
  src/gesture.cpp
  src/performer.cpp
  src/motion.cpp
  src/bvh.cpp
  src/camera.cpp
  src/scene.cpp
  src/texture.cpp
  src/body_geometry.cpp
  src/renderer.cpp
  src/clip.cpp
  src/frame_pose.cpp
  src/dataset.cpp
  src/mjpeg_avi.cpp
)
target_include_directories(digfleet_synth PUBLIC include PRIVATE src)
target_link_libraries(digfleet_synth
  PUBLIC digfleet_core Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
# The sensor stage's square roots vectorize only without errno (the arguments are never negative).
set_source_files_properties(src/renderer.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
