# digfleet_core: header-only vocabulary shared by every module (Result/Error, deterministic RNG).
# It has no dependencies, so depending on it does not couple modules to each other.
add_library(digfleet_core INTERFACE)
target_include_directories(digfleet_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(digfleet_core INTERFACE cxx_std_20)
