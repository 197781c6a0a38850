add_executable(test_experiments experiments_test.cpp)
target_link_libraries(test_experiments PRIVATE digfleet_experiments digfleet_synth GTest::gtest_main
                                               nlohmann_json::nlohmann_json)
target_include_directories(test_experiments PRIVATE ${CMAKE_SOURCE_DIR}/perception/experiments/src
                                                    ${CMAKE_SOURCE_DIR}/tests/perception)
target_compile_definitions(test_experiments PRIVATE DIGFLEET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
digfleet_add_test_suites(test_experiments PROPERTIES TIMEOUT 900)
