# One GoogleTest executable per module; CTest runs each of its suites as one test
# (digfleet_add_test_suites, cmake/DigfleetTestSuites.cmake).
#
# The test sources are compiled at -O1 in the optimized builds: their own code is fixtures and
# assertions, while the code under test is in the module libraries, at the build type's level.
# They took 750 of the build's 1,840 s of compiler time at -O3 and take about 500 at -O1 on the
# 2-core host (2026-12-21); test_perception and test_synth run as fast either way (57 s, 7 s).
add_compile_options($<$<CONFIG:Release,RelWithDebInfo>:-O1>)
set(DIGFLEET_SHARED_DIR_ABS "${DIGFLEET_SHARED_DIR}")
add_subdirectory(synth)
add_subdirectory(interpreter)
add_subdirectory(perception)
add_subdirectory(experiments)
add_subdirectory(core)
add_subdirectory(app)
foreach(module planner sim2d fleet scenarios e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST DIGFLEET_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()
