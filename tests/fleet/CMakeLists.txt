# The fleet's tests: pure allocation functions, the Drive contract, the in-process fleet over
# real DDS (one participant), processes on loopback (fleet_node) and DDS Security.
add_executable(fleet_node fleet_node.cpp)
target_link_libraries(fleet_node PRIVATE digfleet_fleet_sim CLI11::CLI11)

add_executable(test_fleet
  allocation_test.cpp
  drive_contract_test.cpp
  in_process_test.cpp
  process_test.cpp
  security_test.cpp
)
target_link_libraries(test_fleet PRIVATE digfleet_fleet digfleet_fleet_sim GTest::gtest_main)
add_dependencies(test_fleet fleet_node)
target_compile_definitions(test_fleet PRIVATE
  DIGFLEET_FLEET_NODE="$<TARGET_FILE:fleet_node>"
  DIGFLEET_PKI_SCRIPT="${CMAKE_SOURCE_DIR}/fleet/security/make-test-pki.sh")
digfleet_add_test_suites(test_fleet PROPERTIES TIMEOUT 300)
