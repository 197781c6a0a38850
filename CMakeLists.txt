cmake_minimum_required(VERSION 3.25)
project(digfleet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DIGFLEET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DIGFLEET_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DIGFLEET_BUILD_BENCH "Build the benchmark programs in bench/" ON)
set(DIGFLEET_SKIP_MODULES "" CACHE STRING "Modules to leave out of this build (a list, e.g. planner;sim2d)")
option(DIGFLEET_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(DIGFLEET_UNITY_BUILD "Compile the libtorch-heavy targets in batches of sources (see digfleet_unity_build)" ON)

# libtorch's headers cost about 20 s of compiler time per source file on this machine, and the
# perception library, the CLI and the model tests include them (or headers almost as heavy) in
# most of their files. A target passed here is compiled as batches of 8 sources joined into one
# translation unit, so those headers are parsed and their inline code optimized once per batch:
# the perception library takes 180 s of compiler time instead of 553 s. The sources themselves
# stay one concept per file; a developer editing one file may turn this off for faster rebuilds.
function(digfleet_unity_build target)
  if(DIGFLEET_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()

add_compile_options(-Wall -Wextra -Werror)
if(DIGFLEET_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DIGFLEET_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the shared material (paper, real mocap and video, detector weights) lives: beside the repo.
set(DIGFLEET_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Path to the shared/ folder")

# The shipped models that every default points at (the CLI, scenarios, benchmarks): a new model
# ships by changing these two lines. The cnn detector is the one whose boxes DiG-Net's last
# stages were trained at.
set(DIGFLEET_SHIPPED_MODEL "${CMAKE_SOURCE_DIR}/models/dignet.pt")
set(DIGFLEET_SHIPPED_CNN_DETECTOR "${CMAKE_SOURCE_DIR}/models/cnn-detector-scenes.pt")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video dnn objdetect)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Torch REQUIRED)  # linked privately by digfleet_perception only

# Modules, in dependency order. Each has one library and a narrow public header folder
# include/digfleet/<module>/. Modules listed in MODULES_PENDING have their folder and scope
# (see the folder's README.md) but no sources yet: they are added as their issues land.
add_subdirectory(core)
add_subdirectory(perception)
add_subdirectory(interpreter)
# Modules whose issues are in progress join the build as soon as their CMakeLists.txt exists.
foreach(module planner sim2d fleet scenarios)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST DIGFLEET_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

add_subdirectory(app)

if(DIGFLEET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(${CMAKE_SOURCE_DIR}/cmake/DigfleetTestSuites.cmake)
  add_subdirectory(tests)
endif()

if(DIGFLEET_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
