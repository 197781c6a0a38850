# The digfleet executable: one main, one file per subcommand; links only public module headers.
add_executable(digfleet main.cpp synth_command.cpp)
target_link_libraries(digfleet PRIVATE digfleet_synth CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(digfleet PRIVATE
  DIGFLEET_VERSION="${PROJECT_VERSION}"
  DIGFLEET_DEFAULT_MOCAP_DIR="${DIGFLEET_SHARED_DIR}/data/mocap/cmu")
