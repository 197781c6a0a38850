# digfleet_perception: the recognizer's front end (video sources, frame selection, person
# detection and tracking, crop, optical flow, depth, clip tensors). libtorch stays inside this
# library when the model lands (issue 4).
add_subdirectory(synth)
add_library(digfleet_perception
  src/video_source.cpp
  src/frame_selection.cpp
  src/person_detector.cpp
  src/tracker.cpp
  src/clip_tensor.cpp
  src/front_end.cpp
  src/dataset_cache.cpp
  src/range_detector.cpp
)
target_include_directories(digfleet_perception PUBLIC include PRIVATE src)
target_link_libraries(digfleet_perception
  PUBLIC digfleet_core opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_dnn opencv_objdetect
          nlohmann_json::nlohmann_json)
