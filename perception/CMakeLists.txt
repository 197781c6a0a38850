# digfleet_perception: the recognizer's front end (video sources, frame selection, person
# detection and tracking, crop, optical flow, depth, clip tensors) and the DiG-Net model, its loss,
# optimizer, training and metrics. libtorch is linked privately: no public header includes it.
add_subdirectory(synth)
add_library(digfleet_perception
  src/video_source.cpp
  src/frame_selection.cpp
  src/person_detector.cpp
  src/tracker.cpp
  src/person_search.cpp
  src/motion_cue.cpp
  src/frame_lookahead.cpp
  src/camera_motion.cpp
  src/clip_tensor.cpp
  src/front_end.cpp
  src/dataset_cache.cpp
  src/range_detector.cpp
  src/cnn_detector.cpp
  src/cnn_detector_training.cpp
  src/detector_file.cpp
  src/detector/center_net.cpp
  src/detector/training_samples.cpp
  src/detector/hog_pyramid.cpp
  src/metrics.cpp
  src/paired_comparison.cpp
  src/multi_view.cpp
  src/stream_recognizer.cpp
  src/model/dignet.cpp
  src/model/baselines.cpp
  src/model/classifier.cpp
  src/model/rstdal.cpp
  src/model/lion.cpp
  src/model/augment.cpp
  src/model/weight_average.cpp
  src/model/pose_head.cpp
  src/model/pose_network.cpp
  src/model/pose_route_training.cpp
  src/model/schedule.cpp
  src/model/gesture_model.cpp
  src/model/tagged_archive.cpp
  src/model/training.cpp
)
target_include_directories(digfleet_perception PUBLIC include PRIVATE src)
target_link_libraries(digfleet_perception
  PUBLIC digfleet_core opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_dnn opencv_objdetect
          nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
# libtorch stays private: no public header of this library includes torch.
target_include_directories(digfleet_perception SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
digfleet_unity_build(digfleet_perception)
add_subdirectory(experiments)
