# Benchmarks: measured and reported, never asserted in make test.
add_executable(bench_synth bench_synth.cpp)
target_link_libraries(bench_synth PRIVATE digfleet_synth benchmark::benchmark)
target_compile_definitions(bench_synth PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}")

add_executable(bench_interpreter bench_interpreter.cpp)
target_link_libraries(bench_interpreter PRIVATE digfleet_interpreter benchmark::benchmark)
target_compile_definitions(bench_interpreter PRIVATE DIGFLEET_GRAMMAR_DIR="${CMAKE_SOURCE_DIR}/interpreter/grammars")

add_executable(bench_perception bench_perception.cpp)
target_link_libraries(bench_perception PRIVATE digfleet_perception digfleet_synth benchmark::benchmark)
target_compile_definitions(bench_perception PRIVATE DIGFLEET_SHARED_DIR="${DIGFLEET_SHARED_DIR}"
                                                   DIGFLEET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   DIGFLEET_SHIPPED_CNN_DETECTOR="${DIGFLEET_SHIPPED_CNN_DETECTOR}")

# Benchmarks of modules in progress: bench/<module>/CMakeLists.txt joins when it exists.
foreach(module planner sim2d fleet scenarios)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST DIGFLEET_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

add_executable(bench_recognizer bench_recognizer.cpp)
target_link_libraries(bench_recognizer PRIVATE digfleet_perception digfleet_synth)
target_compile_definitions(bench_recognizer PRIVATE DIGFLEET_SHIPPED_MODEL="${DIGFLEET_SHIPPED_MODEL}"
                                                   DIGFLEET_SHIPPED_CNN_DETECTOR="${DIGFLEET_SHIPPED_CNN_DETECTOR}")

# DiG-Net's training step by phase; it reads the model's private headers, as test_model does.
add_executable(bench_training bench_training.cpp)
target_link_libraries(bench_training PRIVATE digfleet_perception ${TORCH_LIBRARIES})
target_include_directories(bench_training PRIVATE ${CMAKE_SOURCE_DIR}/perception/src)
target_include_directories(bench_training SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_definitions(bench_training PRIVATE DIGFLEET_SHIPPED_MODEL="${DIGFLEET_SHIPPED_MODEL}"
                                                 DIGFLEET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The accuracy the generator's ground-truth poses allow (an upper bound for issue 4, not a speed).
add_executable(bench_pose_ceiling pose_ceiling.cpp)
target_link_libraries(bench_pose_ceiling PRIVATE digfleet_synth CLI11::CLI11 nlohmann_json::nlohmann_json
                                                 ${TORCH_LIBRARIES})
target_include_directories(bench_pose_ceiling SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_definitions(bench_pose_ceiling PRIVATE
  DIGFLEET_DEFAULT_MOCAP_DIR="${DIGFLEET_SHARED_DIR}/data/mocap/cmu")

# A pose reader's keypoint error by keypoint and distance band, for the pose benches below; it
# reads the model's private headers, as bench_training does.
add_library(bench_keypoint_report STATIC keypoint_report.cpp)
target_link_libraries(bench_keypoint_report PUBLIC digfleet_perception nlohmann_json::nlohmann_json
                                                   ${TORCH_LIBRARIES})
target_include_directories(bench_keypoint_report PUBLIC ${CMAKE_SOURCE_DIR}/perception/src)
target_include_directories(bench_keypoint_report SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})

# Where a trained pose head's keypoint error lies (an analysis for issue 4, not a speed).
add_executable(bench_pose_head_error pose_head_error.cpp)
target_link_libraries(bench_pose_head_error PRIVATE bench_keypoint_report CLI11::CLI11)

# A pose network on the clips' pixels and the pose oracle's temporal network on what it reads: the
# two-stage recognizer the pose oracle points to (an experiment for issue 4, not a speed).
add_executable(bench_pose_network pose_network.cpp)
target_link_libraries(bench_pose_network PRIVATE bench_keypoint_report CLI11::CLI11)
