# digfleet_fleet: IDL types, RAII over the Cyclone DDS C API, coordinator, robot agents, task
# allocation and failure handling. Depends on planner, interpreter and core; Cyclone DDS is a
# private dependency (no public header includes dds/dds.h). idlc's generated C is compiled as C.
enable_language(C)
find_package(CycloneDDS REQUIRED)
find_package(spdlog REQUIRED)

idlc_generate(TARGET digfleet_fleet_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/digfleet_msgs.idl
              DEFAULT_EXTENSIBILITY final WARNINGS no-implicit-extensibility)

add_library(digfleet_fleet
  src/dds.cpp
  src/messages.cpp
  src/types.cpp
  src/allocation.cpp
  src/kinematic_drive.cpp
  src/coordinator.cpp
  src/agent.cpp
  src/in_process.cpp
  src/endpoints.cpp
)
target_include_directories(digfleet_fleet PUBLIC include PRIVATE src)
target_link_libraries(digfleet_fleet
  PUBLIC digfleet_core digfleet_planner digfleet_interpreter
  PRIVATE digfleet_fleet_msgs CycloneDDS::ddsc spdlog::spdlog)

# The sim2d-backed Drive, kept apart so that digfleet_fleet does not depend on sim2d.
if(TARGET digfleet_sim2d)
  add_library(digfleet_fleet_sim sim/src/sim_drive.cpp sim/src/node.cpp)
  target_include_directories(digfleet_fleet_sim PUBLIC sim/include)
  target_link_libraries(digfleet_fleet_sim PUBLIC digfleet_fleet digfleet_sim2d
                        PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)
endif()
