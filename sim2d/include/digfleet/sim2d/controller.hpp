#pragma once
// Regulated pure pursuit (Macenski et al. 2023, as in Nav2): the robot steers along the arc
// through a lookahead point of the path, at the path's speed, slowed in tight curves and near
// obstacles, limited in acceleration, and decelerating to a halt at the goal or on stop().
// The control law is a set of pure functions (namespace pursuit), tested directly; the
// PathFollower class only keeps the progress along the path and the last command.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"

namespace digfleet::sim2d {

struct PursuitConfig {
  double desired_speed = 0.8;          // m/s, used where the path's speed is 0
  double max_speed = 1.2;              // m/s
  double max_accel = 1.0;              // m/s^2, speeding up
  double max_decel = 1.0;              // m/s^2, braking (stop() and the goal approach)
  double max_turn_rate = 1.8;          // rad/s
  double lookahead_time = 1.2;         // s: lookahead = speed * lookahead_time, clamped
  double min_lookahead = 0.35;         // m
  double max_lookahead = 1.5;          // m
  double regulation_min_radius = 0.9;  // m: below this turning radius the speed scales down
  double proximity_distance = 0.7;     // m: closer to an obstacle than this, the speed scales
  double proximity_gain = 1.0;         //    by gain * distance / proximity_distance (<= 1)
  double min_approach_speed = 0.05;    // m/s: the regulated speed never drops below this
  double goal_tolerance = 0.05;        // m: the goal counts as reached within this distance
};

namespace pursuit {

struct LookaheadPoint {
  Vec2 point;               // m, world
  std::size_t segment = 0;  // index i of the segment [i, i+1] it lies on
  bool at_end = false;      // the path ended before the lookahead distance: the last point
};

// Lookahead distance for a speed: clamp(|speed| * time, min, max) (m).
double lookahead_distance(double speed, const PursuitConfig& config);

// Closest point of the polyline to p, searched on segments [from_segment, end) (m).
struct Projection {
  Vec2 point;
  std::size_t segment = 0;
  double t = 0.0;         // in [0, 1] along the segment
  double distance = 0.0;  // from p (m)
};
// Searches segments [from_segment, to_segment) (to_segment clamped to the segment count).
Projection project_onto(const std::vector<Vec2>& polyline, const Vec2& p,
                        std::size_t from_segment = 0, std::size_t to_segment = SIZE_MAX);

// The first point along the polyline, at or after `projection`, that lies `lookahead` from p
// (the circle-segment intersection); the last point when the path is shorter.
LookaheadPoint find_lookahead_point(const std::vector<Vec2>& polyline, const Vec2& p,
                                    const Projection& projection, double lookahead);

// Curvature of the arc from the robot pose through a point: kappa = 2 y / L^2, with y the
// point's lateral offset in the robot frame and L its distance (1/m, positive turns left).
double curvature_to_point(const Pose2D& pose, const Vec2& point);

// Curvature regulation: below the minimum radius, speed *= radius / min_radius (m/s).
double curvature_regulated_speed(double speed, double curvature, double min_radius);
// Proximity regulation: within proximity_distance of an obstacle, speed *= gain * d / dist.
double proximity_regulated_speed(double speed, double obstacle_distance,
                                 const PursuitConfig& config);
// Braking distance from speed v at deceleration a: v^2 / (2 a) (m).
double braking_distance(double speed, double decel);
// The highest speed that can still stop within `distance` at `decel`: sqrt(2 a d) (m/s).
double approach_speed_limit(double distance, double decel);
// Moves `current` towards `target` by at most `max_delta`.
double rate_limit(double current, double target, double max_delta);

// Distance along the polyline from a projection to its end (m).
double remaining_length(const std::vector<Vec2>& polyline, const Projection& projection);

}  // namespace pursuit

struct VelocityCommand {
  double speed = 0.0;      // m/s, signed
  double turn_rate = 0.0;  // rad/s
};

class PathFollower {
 public:
  enum class Status { kIdle, kTracking, kStopping, kReached, kStopped };

  explicit PathFollower(PursuitConfig config = {});

  // Starts tracking a path; an empty path leaves the follower idle. The path's speeds set the
  // cruise speed (0: desired_speed); its times are not chased (the fleet re-times on delay).
  void set_path(const TimedPath& path);
  // Brakes at max_decel along the current arc until halted (status kStopped).
  void stop();
  // The command for the robot at `pose`, moving at `speed` (m/s), `dt` after the last call;
  // `obstacle_distance` (m) feeds the proximity regulation.
  VelocityCommand update(const Pose2D& pose, double speed, double dt, double obstacle_distance);

  Status status() const { return status_; }
  const PursuitConfig& config() const { return config_; }
  const TimedPath& path() const { return path_; }
  // Distance left along the path from the robot's projection (m).
  double remaining() const { return remaining_; }
  // The last lookahead point (for drawing).
  std::optional<Vec2> lookahead() const { return lookahead_; }
  // Distance from the robot to the path at the last update (m).
  double cross_track_error() const { return cross_track_error_; }

 private:
  PursuitConfig config_;
  // A run: a stretch of the path driven in one direction (Reeds-Shepp paths reverse at cusps).
  struct Run {
    std::vector<Vec2> polyline;
    std::vector<double> speeds;  // |speed| at each polyline point (m/s)
    std::vector<double> arc;     // arc length from the run's start to each point (m)
    double direction = 1.0;      // +1 forwards, -1 backwards
  };
  static double run_remaining(const Run& run, const pursuit::Projection& projection);
  TimedPath path_;
  std::vector<Run> runs_;
  std::size_t run_ = 0;
  std::size_t segment_ = 0;
  double last_speed_ = 0.0;
  double last_curvature_ = 0.0;
  double cross_track_error_ = 0.0;
  double remaining_ = 0.0;
  std::optional<Vec2> lookahead_;
  Status status_ = Status::kIdle;
};

}  // namespace digfleet::sim2d
