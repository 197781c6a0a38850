#pragma once
// What both fleet drivers do the same way when they drive a World robot along a path: the
// pursuit limits of a robot's body, and the heading a robot turns to in place before pure
// pursuit takes over (it cannot turn on the spot and would creep into whatever it faces).

#include <algorithm>
#include <cmath>
#include <numbers>

#include "digfleet/core/path.hpp"
#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::scenarios {

// rad: a robot facing within this of the path's first heading starts pure pursuit at once.
inline constexpr double kAlignToleranceRad = 0.2;

// `base` capped by the body's speed and turn rate.
inline sim2d::PursuitConfig pursuit_for(const sim2d::PursuitConfig& base,
                                        const sim2d::RobotConfig& body) {
  sim2d::PursuitConfig p = base;
  p.max_speed = std::min(p.max_speed, body.max_speed);
  p.desired_speed = std::min(p.desired_speed, p.max_speed);
  p.max_turn_rate = std::min(p.max_turn_rate, body.max_turn_rate);
  return p;
}

// The direction of travel at the path's start (the first point 0.2 m away), or the final yaw of
// a path that only turns.
inline double first_heading(const TimedPath& path, const Pose2D& start) {
  for (const PathPoint& p : path.points) {
    if (std::hypot(p.pose.x - start.x, p.pose.y - start.y) > 0.2) {
      const double yaw = std::atan2(p.pose.y - start.y, p.pose.x - start.x);
      return p.speed < 0 ? yaw + std::numbers::pi : yaw;
    }
  }
  return path.points.empty() ? start.yaw : path.points.back().pose.yaw;
}

}  // namespace digfleet::scenarios
