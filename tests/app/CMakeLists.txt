# The command-line contract: exit codes and messages of the digfleet executable.
add_test(NAME cli.contract
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:digfleet>)
# About 85 runs of the executable, one after another (100-150 s): its COST starts it first, so that
# a fresh build's `ctest -j` (no timings of its own yet) does not end waiting on it alone.
set_tests_properties(cli.contract PROPERTIES TIMEOUT 300 COST 150)
