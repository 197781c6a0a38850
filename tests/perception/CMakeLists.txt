add_executable(test_perception video_source_test.cpp frame_selection_test.cpp detector_test.cpp clip_tensor_test.cpp
                               person_search_test.cpp motion_cue_test.cpp frame_lookahead_test.cpp
                               stream_recognizer_test.cpp curriculum_configuration_test.cpp
                               camera_motion_test.cpp paired_comparison_test.cpp)
target_link_libraries(test_perception PRIVATE digfleet_perception digfleet_synth GTest::gtest_main opencv_imgcodecs
                                              opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(test_perception PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}"
                                                  DIGFLEET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
digfleet_add_test_suites(test_perception PROPERTIES TIMEOUT 900)

# The model's tests reach its internals (torch modules, loss, optimizer) through the library's
# private headers; they are the only test sources that include torch.
add_executable(test_model model_test.cpp pose_route_test.cpp schedule_test.cpp classifier_contract_test.cpp metrics_test.cpp multi_view_test.cpp
                          cnn_detector_test.cpp training_samples_test.cpp)
target_link_libraries(test_model PRIVATE digfleet_perception digfleet_synth GTest::gtest_main ${TORCH_LIBRARIES})
target_include_directories(test_model PRIVATE ${CMAKE_SOURCE_DIR}/perception/src)
digfleet_unity_build(test_model)
# Under the sanitizers GCC 12's flow analysis flags libtorch's own inline headers (c10::optional
# copies of at::Generator in Tensor::normal_ and friends) as maybe-uninitialized: a false positive
# in code that is not ours, which -Werror would turn into a failed build.
if(DIGFLEET_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_model PRIVATE -Wno-maybe-uninitialized)
endif()
digfleet_add_test_suites(test_model PROPERTIES TIMEOUT 900)
