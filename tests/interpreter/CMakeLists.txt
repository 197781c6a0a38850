add_executable(test_interpreter segmenter_test.cpp grammar_test.cpp matcher_test.cpp vocabulary_test.cpp)
target_link_libraries(test_interpreter PRIVATE digfleet_interpreter digfleet_synth GTest::gtest_main)
target_compile_definitions(test_interpreter PRIVATE DIGFLEET_GRAMMAR_DIR="${CMAKE_SOURCE_DIR}/interpreter/grammars")
digfleet_add_test_suites(test_interpreter)

# The fuzz target runs under a portable driver in every build (bounded: a fixed number of
# mutated inputs), and under libFuzzer with -DDIGFLEET_FUZZ=ON and clang (make fuzz).
add_executable(fuzz_interpreter_driver fuzz_interpreter.cpp fuzz_driver.cpp)
target_link_libraries(fuzz_interpreter_driver PRIVATE digfleet_interpreter)
add_test(NAME fuzz.interpreter_bounded
         COMMAND fuzz_interpreter_driver 400000 ${CMAKE_SOURCE_DIR}/interpreter/grammars/assistive.gram
                 ${CMAKE_SOURCE_DIR}/interpreter/grammars/factory.gram)
set_tests_properties(fuzz.interpreter_bounded PROPERTIES TIMEOUT 300)
if(DIGFLEET_FUZZ)
  add_executable(fuzz_interpreter fuzz_interpreter.cpp)
  target_link_options(fuzz_interpreter PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_interpreter PRIVATE digfleet_interpreter)
endif()
