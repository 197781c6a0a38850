add_executable(test_planner
  geometry_test.cpp
  goals_test.cpp
  timing_test.cpp
  path_planner_test.cpp
  traffic_test.cpp
)
target_link_libraries(test_planner PRIVATE digfleet_planner GTest::gtest GTest::gmock)
target_sources(test_planner PRIVATE test_main.cpp)
digfleet_add_test_suites(test_planner)
