add_executable(test_synth
  gesture_test.cpp
  motion_test.cpp
  bvh_test.cpp
  camera_test.cpp
  renderer_test.cpp
  clip_test.cpp
  dataset_test.cpp
  frame_pose_test.cpp
)
target_link_libraries(test_synth PRIVATE digfleet_synth GTest::gtest_main opencv_videoio opencv_imgproc opencv_imgcodecs
                                         nlohmann_json::nlohmann_json)
target_compile_definitions(test_synth PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}")
digfleet_add_test_suites(test_synth PROPERTIES TIMEOUT 300)
