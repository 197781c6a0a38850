add_executable(test_sim2d
  map_io_test.cpp
  world_test.cpp
  controller_test.cpp
  camera_test.cpp
  topdown_test.cpp
)
target_link_libraries(test_sim2d PRIVATE digfleet_sim2d GTest::gtest_main opencv_imgcodecs opencv_videoio)
target_compile_definitions(test_sim2d PRIVATE
  DIGFLEET_SIM2D_MAPS_DIR="${CMAKE_SOURCE_DIR}/sim2d/maps")
digfleet_add_test_suites(test_sim2d PROPERTIES TIMEOUT 300)
