add_executable(test_scenarios
  loader_test.cpp
  script_test.cpp
  fusion_test.cpp
  metrics_test.cpp
  runner_test.cpp
  dds_fleet_test.cpp
)
target_link_libraries(test_scenarios PRIVATE digfleet_scenarios GTest::gtest_main)
target_compile_definitions(test_scenarios PRIVATE
  DIGFLEET_SCENARIO_LIBRARY_DIR="${CMAKE_SOURCE_DIR}/scenarios/library"
  DIGFLEET_SCENARIO_EVAL_DIR="${CMAKE_SOURCE_DIR}/scenarios/eval"
  DIGFLEET_SIM2D_MAPS_DIR="${CMAKE_SOURCE_DIR}/sim2d/maps")
gtest_discover_tests(test_scenarios DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
