# Benchmarks: measured and reported, never asserted in make test.
add_executable(bench_synth bench_synth.cpp)
target_link_libraries(bench_synth PRIVATE digfleet_synth benchmark::benchmark)
target_compile_definitions(bench_synth PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}")
