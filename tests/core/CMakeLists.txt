add_executable(test_core map_test.cpp fnv1a_test.cpp pose_tracks_test.cpp)
target_link_libraries(test_core PRIVATE digfleet_core GTest::gtest_main)
digfleet_add_test_suites(test_core)
