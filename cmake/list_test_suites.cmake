# Run by digfleet_add_test_suites after a test binary is built: lists its GoogleTest suites and
# writes the CTest file that registers one test per suite.
# Inputs (-D): EXECUTABLE, OUTPUT, and "|"-separated ONLY, EXCLUDE and PROPERTIES.
cmake_minimum_required(VERSION 3.25)  # a script run with -P sets no policies of its own
string(REPLACE "|" ";" only "${ONLY}")
string(REPLACE "|" ";" exclude "${EXCLUDE}")
string(REPLACE "|" ";" properties "${PROPERTIES}")

execute_process(COMMAND "${EXECUTABLE}" --gtest_list_tests
                OUTPUT_VARIABLE listing ERROR_VARIABLE errors RESULT_VARIABLE status TIMEOUT 120)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${EXECUTABLE} --gtest_list_tests failed (${status}):\n${listing}\n${errors}")
endif()

# A suite line starts at the first column and ends with "."; a typed suite's line carries
# "  # TypeParam = ..." after it. Case lines are indented.
string(REPLACE "\n" ";" lines "${listing}")
set(suites "")
foreach(line IN LISTS lines)
  if(line MATCHES "^([^ #][^ ]*)\\.( .*)?$")
    set(suite "${CMAKE_MATCH_1}")
    string(REGEX REPLACE "/[0-9]+$" "" family "${suite}")
    string(REGEX REPLACE "^[^/]+/" "" family "${family}")  # an instantiation prefix, Prefix/Suite
    if(only AND NOT family IN_LIST only)
      continue()
    endif()
    if(family IN_LIST exclude)
      continue()
    endif()
    list(APPEND suites "${suite}")
  endif()
endforeach()
if(NOT suites)
  message(FATAL_ERROR "${EXECUTABLE}: no GoogleTest suite to register (ONLY '${ONLY}', EXCLUDE '${EXCLUDE}')")
endif()

set(content "# Generated from `${EXECUTABLE} --gtest_list_tests`; do not edit.\n")
foreach(suite IN LISTS suites)
  string(APPEND content "add_test([==[${suite}]==] [==[${EXECUTABLE}]==] [==[--gtest_filter=${suite}.*]==])\n")
  if(properties)
    string(APPEND content "set_tests_properties([==[${suite}]==] PROPERTIES")
    foreach(item IN LISTS properties)
      string(APPEND content " [==[${item}]==]")
    endforeach()
    string(APPEND content ")\n")
  endif()
endforeach()
file(WRITE "${OUTPUT}" "${content}")
