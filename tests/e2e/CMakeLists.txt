add_executable(test_e2e e2e_test.cpp)
target_link_libraries(test_e2e PRIVATE digfleet_scenarios GTest::gtest_main)
target_compile_definitions(test_e2e PRIVATE
  DIGFLEET_SCENARIO_LIBRARY_DIR="${CMAKE_SOURCE_DIR}/scenarios/library")
digfleet_add_test_suites(test_e2e PROPERTIES TIMEOUT 900)
