# digfleet_interpreter: token segmentation, the grammar language and its automaton. Depends on
# no other module (only the header-only digfleet_core).
add_library(digfleet_interpreter
  src/segmenter.cpp
  src/grammar_parser.cpp
  src/matcher.cpp
)
target_include_directories(digfleet_interpreter PUBLIC include PRIVATE src)
target_link_libraries(digfleet_interpreter PUBLIC digfleet_core)
