# One GoogleTest executable per module; CTest runs each test case separately.
set(DIGFLEET_SHARED_DIR_ABS "${DIGFLEET_SHARED_DIR}")
add_subdirectory(synth)
add_subdirectory(interpreter)
add_subdirectory(perception)
add_subdirectory(app)
