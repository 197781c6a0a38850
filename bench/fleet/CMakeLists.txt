# Fleet timings over DDS loopback: command-to-assignment latency (one process, two processes),
# planner + allocation for 10 robots, coordinator round time against fleet size. Not a test.
add_executable(bench_fleet bench_fleet.cpp)
target_link_libraries(bench_fleet PRIVATE digfleet_fleet digfleet_fleet_sim)
