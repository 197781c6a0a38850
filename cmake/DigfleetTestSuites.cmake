# digfleet_add_test_suites(TARGET [ONLY suite...] [EXCLUDE suite...] [PROPERTIES name value...])
#
# Registers each GoogleTest suite of TARGET as one CTest test, named after the suite, that runs
# the suite's cases in one process (`--gtest_filter=Suite.*`). Every binary linked with libtorch
# takes 1.1-1.5 s to start on this project's 2-core host before its first case runs; one process
# per case (gtest_discover_tests) spent about 330 of those starts, 3.5 minutes of `make test`'s
# wall time, on loading libraries. A failing suite still names its failing cases in its output.
#
# The suites are listed after each build of TARGET (`--gtest_list_tests`, POST_BUILD), so adding a
# suite needs no CMake change. ONLY and EXCLUDE pick suites by their exact names (a typed or
# parameterized suite is matched without its "/N" instance suffix); PROPERTIES are set on each
# registered test, as in set_tests_properties. A TIMEOUT among them (seconds, for the whole suite)
# is multiplied by DIGFLEET_TEST_TIMEOUT_SCALE: 4 under the sanitizers, whose suites run several
# times slower, 1 otherwise.
set(DIGFLEET_LIST_TEST_SUITES_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/list_test_suites.cmake")
if(DIGFLEET_SANITIZE)
  set(default_scale 4)
else()
  set(default_scale 1)
endif()
set(DIGFLEET_TEST_TIMEOUT_SCALE ${default_scale} CACHE STRING "Factor on every test suite's TIMEOUT")

function(digfleet_add_test_suites target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "ONLY;EXCLUDE;PROPERTIES")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "digfleet_add_test_suites(${target}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  get_property(count DIRECTORY PROPERTY DIGFLEET_TEST_SUITE_LISTS)
  if(NOT count)
    set(count 0)
  endif()
  math(EXPR count "${count} + 1")
  set_property(DIRECTORY PROPERTY DIGFLEET_TEST_SUITE_LISTS ${count})
  set(tests_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_${count}.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_${count}_include.cmake")
  # Lists pass through the command line with "|" between their items.
  string(REPLACE ";" "|" only "${ARG_ONLY}")
  string(REPLACE ";" "|" exclude "${ARG_EXCLUDE}")
  set(scaled_properties "")
  set(next_is_timeout FALSE)
  foreach(item IN LISTS ARG_PROPERTIES)
    if(next_is_timeout)
      math(EXPR item "${item} * ${DIGFLEET_TEST_TIMEOUT_SCALE}")
    endif()
    string(COMPARE EQUAL "${item}" TIMEOUT next_is_timeout)
    list(APPEND scaled_properties "${item}")
  endforeach()
  string(REPLACE ";" "|" properties "${scaled_properties}")
  add_custom_command(
    TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} "-DEXECUTABLE=$<TARGET_FILE:${target}>" "-DOUTPUT=${tests_file}"
            "-DONLY=${only}" "-DEXCLUDE=${exclude}" "-DPROPERTIES=${properties}"
            -P "${DIGFLEET_LIST_TEST_SUITES_SCRIPT}"
    BYPRODUCTS "${tests_file}"
    VERBATIM)
  file(WRITE "${include_file}"
       "if(EXISTS \"${tests_file}\")\n"
       "  include(\"${tests_file}\")\n"
       "else()\n"
       "  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()
