add_executable(test_scenarios
  loader_test.cpp
  script_test.cpp
  fusion_test.cpp
  moving_camera_test.cpp
  metrics_test.cpp
  runner_test.cpp
  dds_fleet_test.cpp
)
target_link_libraries(test_scenarios PRIVATE digfleet_scenarios GTest::gtest_main)
target_compile_definitions(test_scenarios PRIVATE
  DIGFLEET_SCENARIO_LIBRARY_DIR="${CMAKE_SOURCE_DIR}/scenarios/library"
  DIGFLEET_SCENARIO_EVAL_DIR="${CMAKE_SOURCE_DIR}/scenarios/eval"
  DIGFLEET_SIM2D_MAPS_DIR="${CMAKE_SOURCE_DIR}/sim2d/maps")
if(DIGFLEET_SANITIZE)
  # OpenCV's camera probing (cv::VideoCapture on an index) leaks inside libusb and a backend
  # plugin it unloads, not in this code: the live-camera test runs without LeakSanitizer there;
  # every other test keeps it.
  digfleet_add_test_suites(test_scenarios EXCLUDE LiveCamera PROPERTIES TIMEOUT 300)
  digfleet_add_test_suites(test_scenarios ONLY LiveCamera PROPERTIES TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
else()
  digfleet_add_test_suites(test_scenarios PROPERTIES TIMEOUT 300)
endif()
