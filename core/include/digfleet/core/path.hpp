#pragma once
// The timed path: what the planner produces, the fleet carries over DDS and sim2d's controller
// tracks. A plain value type so that neither module depends on the other.

#include <string>
#include <vector>

#include "digfleet/core/map.hpp"

namespace digfleet {

struct PathPoint {
  Pose2D pose;          // m, m, rad
  double time_s = 0.0;  // s from the start of the path; non-decreasing along the path
  double speed = 0.0;   // m/s, signed: negative drives backwards (Reeds-Shepp reversals)
};

struct TimedPath {
  std::string robot_id;  // who drives it
  std::vector<PathPoint> points;

  bool empty() const { return points.empty(); }
  double duration_s() const { return points.empty() ? 0.0 : points.back().time_s; }
};

}  // namespace digfleet
