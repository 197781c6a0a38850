# digfleet_planner: map geometry, goal resolution, OMPL planning, path timing and space-time
# deconfliction. Depends on no other module (only the header-only digfleet_core); OMPL stays
# private (the public headers do not include it).
find_package(ompl REQUIRED)
add_library(digfleet_planner
  src/geometry.cpp
  src/goals.cpp
  src/timing.cpp
  src/path_planner.cpp
  src/sample_maps.cpp
  src/traffic.cpp
  src/fleet_plan.cpp
)
target_include_directories(digfleet_planner PUBLIC include PRIVATE src)
target_include_directories(digfleet_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(digfleet_planner PUBLIC digfleet_core PRIVATE ${OMPL_LIBRARIES} Eigen3::Eigen)
