# digfleet_sim2d: the Box2D world, differential-drive robots, people, the path-following
# controller, robot cameras (rendered by digfleet_synth) and the top-down view. Box2D and
# yaml-cpp stay private: no public header includes them.
find_package(box2d 2.4 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(digfleet_sim2d
  src/map_geometry.cpp
  src/map_io.cpp
  src/world.cpp
  src/controller.cpp
  src/camera.cpp
  src/topdown.cpp
)
target_include_directories(digfleet_sim2d PUBLIC include PRIVATE src)
target_link_libraries(digfleet_sim2d
  PUBLIC digfleet_core digfleet_synth opencv_core
  PRIVATE box2d::box2d yaml-cpp opencv_imgproc opencv_imgcodecs opencv_videoio)
