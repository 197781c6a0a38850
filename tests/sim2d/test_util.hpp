#pragma once
// Shared fixtures of the sim2d tests: an empty walled room and straight or arc paths.

#include <cmath>

#include "digfleet/core/path.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::sim2d::test {

// A 20 x 10 m room with nothing in it (the bounds are its walls).
inline MapDescription empty_room(double width = 20.0, double height = 10.0) {
  MapDescription map;
  map.name = "room";
  map.min_corner = {0.0, 0.0};
  map.max_corner = {width, height};
  return map;
}

inline World make_world(const MapDescription& map) {
  Result<World> world = World::create(map);
  return std::move(world.value());
}

// Points every `step` metres along a polyline of poses, at `speed`.
inline void append_segment(TimedPath& path, Vec2 from, Vec2 to, double speed, double step = 0.1) {
  const double length = std::hypot(to.x - from.x, to.y - from.y);
  const double yaw = std::atan2(to.y - from.y, to.x - from.x);
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = path.points.empty() ? 0 : 1; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const double t = path.points.empty() ? 0.0 : path.points.back().time_s + length / n / speed;
    path.points.push_back({{from.x + s * (to.x - from.x), from.y + s * (to.y - from.y), yaw},
                           i == 0 ? 0.0 : t,
                           speed});
  }
}

inline TimedPath straight_path(Vec2 from, Vec2 to, double speed) {
  TimedPath path;
  path.robot_id = "r1";
  append_segment(path, from, to, speed);
  return path;
}

}  // namespace digfleet::sim2d::test
