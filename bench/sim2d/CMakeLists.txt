add_executable(bench_sim2d bench_sim2d.cpp)
target_link_libraries(bench_sim2d PRIVATE digfleet_sim2d benchmark::benchmark)
