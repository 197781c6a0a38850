# The digfleet executable: one main, one file per subcommand; links only public module headers.
add_executable(digfleet main.cpp synth_command.cpp interpret_command.cpp
  detect_eval_command.cpp preprocess_command.cpp train_detector_command.cpp
  train_command.cpp eval_command.cpp recognize_command.cpp stream_video.cpp
  experiments_command.cpp compare_command.cpp json_lines.cpp)
# The fleet and scenario subcommands join when their modules are in the build (see
# DIGFLEET_SKIP_MODULES); a full build always has them.
if(TARGET digfleet_fleet_sim)
  target_sources(digfleet PRIVATE coordinator_command.cpp robot_command.cpp)
  target_link_libraries(digfleet PRIVATE digfleet_fleet_sim)
  target_compile_definitions(digfleet PRIVATE DIGFLEET_HAVE_FLEET=1)
endif()
if(TARGET digfleet_scenarios)
  target_sources(digfleet PRIVATE run_command.cpp evaluate_command.cpp eval_stream_command.cpp)
  target_link_libraries(digfleet PRIVATE digfleet_scenarios)
  target_compile_definitions(digfleet PRIVATE DIGFLEET_HAVE_SCENARIOS=1)
endif()
target_link_libraries(digfleet PRIVATE digfleet_synth digfleet_interpreter digfleet_perception digfleet_experiments CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json
  opencv_imgproc opencv_imgcodecs)
digfleet_unity_build(digfleet)
target_compile_definitions(digfleet PRIVATE
  DIGFLEET_VERSION="${PROJECT_VERSION}"
  DIGFLEET_DEFAULT_MOCAP_DIR="${DIGFLEET_SHARED_DIR}/data/mocap/cmu"
  DIGFLEET_DEFAULT_DETECTOR_DIR="${DIGFLEET_SHARED_DIR}/models/yolo-fastest-1.1_body"
  DIGFLEET_DEFAULT_RANGE_MODEL="${CMAKE_SOURCE_DIR}/models/range-detector.yml"
  DIGFLEET_DEFAULT_CNN_MODEL="${DIGFLEET_SHIPPED_CNN_DETECTOR}"
  DIGFLEET_DEFAULT_MODEL="${DIGFLEET_SHIPPED_MODEL}")
