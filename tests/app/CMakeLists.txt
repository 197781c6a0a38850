# The command-line contract: exit codes and messages of the digfleet executable.
add_test(NAME cli.contract
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:digfleet>)
set_tests_properties(cli.contract PROPERTIES TIMEOUT 300)
