add_executable(test_perception video_source_test.cpp frame_selection_test.cpp detector_test.cpp clip_tensor_test.cpp)
target_link_libraries(test_perception PRIVATE digfleet_perception digfleet_synth GTest::gtest_main opencv_imgcodecs
                                              opencv_imgproc)
target_compile_definitions(test_perception PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}"
                                                  DIGFLEET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_perception DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
