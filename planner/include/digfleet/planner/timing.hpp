#pragma once
// Velocity profile: a geometric path (poses) becomes a TimedPath that respects the robot's speed,
// acceleration, turn-rate and lateral-acceleration limits. Trapezoidal along the arc length:
// a forward pass caps v[i+1]^2 <= v[i]^2 + 2 a ds, a backward pass the same from the end, and each
// segment's curvature k = |dyaw| / ds caps its speed at min(v_max, w_max / k, sqrt(a_lat / k)),
// so the robot slows in turns. The robot stops at the ends, at reversals (Reeds-Shepp cusps) and
// for turns in place (consecutive poses at one position), which take a trapezoidal yaw profile.

#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"

namespace digfleet::planner {

struct TimingConfig {
  double max_speed = 1.0;          // m/s, > 0
  double max_accel = 0.5;          // m/s^2, > 0 (also the deceleration limit)
  double max_angular_speed = 1.5;  // rad/s, > 0
  double max_angular_accel = 3.0;  // rad/s^2, > 0
  double max_lateral_accel = 0.5;  // m/s^2, > 0: v^2 * curvature
};

// Times the poses. Speeds are signed: negative where the robot drives backwards (its motion is
// against its heading). Pure.
TimedPath time_path(const std::vector<Pose2D>& poses, const TimingConfig& config = {});

// Duration (s) of a rest-to-rest trapezoidal (or triangular) profile over `distance` with the
// given limits. Pure.
double trapezoid_duration(double distance, double max_speed, double max_accel);

// The pose at time t (s) along the path, interpolated linearly between points (yaw the short
// way round); the first pose before the start and the last after the end.
Pose2D pose_at(const TimedPath& path, double t);

// Arc length (m) of the path's positions.
double path_length(const std::vector<Pose2D>& poses);

}  // namespace digfleet::planner
