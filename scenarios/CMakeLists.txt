# digfleet_scenarios: the YAML scenario format and loader, gesture scripts, fusion of several
# robots' recognitions, the end-to-end runner (sim2d world + robot cameras + DiG-Net + interpreter
# + fleet driving: the DDS fleet's coordinator and agents, or the direct driver), outcome checks
# and batch metrics. yaml-cpp, nlohmann-json and the fleet module stay private.
find_package(yaml-cpp REQUIRED)

add_library(digfleet_scenarios
  src/scenario_loader.cpp
  src/script.cpp
  src/fusion.cpp
  src/moving_camera.cpp
  src/metrics.cpp
  src/direct_fleet.cpp
  src/dds_fleet.cpp
  src/recognizers.cpp
  src/runner.cpp
  src/result_json.cpp
)
target_include_directories(digfleet_scenarios PUBLIC include PRIVATE src)
target_link_libraries(digfleet_scenarios
  PUBLIC digfleet_core digfleet_sim2d digfleet_interpreter digfleet_perception digfleet_planner
  PRIVATE digfleet_fleet yaml-cpp nlohmann_json::nlohmann_json opencv_imgproc)
target_compile_definitions(digfleet_scenarios PRIVATE
  DIGFLEET_SCENARIOS_DEFAULT_MODEL="${DIGFLEET_SHIPPED_MODEL}"
  DIGFLEET_SCENARIOS_DEFAULT_DETECTOR="${DIGFLEET_SHIPPED_CNN_DETECTOR}"
  DIGFLEET_SCENARIOS_DEFAULT_GRAMMAR="${CMAKE_SOURCE_DIR}/interpreter/grammars/assistive.gram")
