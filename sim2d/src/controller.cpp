#include "digfleet/sim2d/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace digfleet::sim2d {
namespace pursuit {

double lookahead_distance(double speed, const PursuitConfig& config) {
  return std::clamp(std::abs(speed) * config.lookahead_time, config.min_lookahead,
                    config.max_lookahead);
}

Projection project_onto(const std::vector<Vec2>& polyline, const Vec2& p, std::size_t from_segment,
                        std::size_t to_segment) {
  Projection best;
  best.distance = std::numeric_limits<double>::infinity();
  if (polyline.empty()) return best;
  if (polyline.size() == 1) {
    best.point = polyline[0];
    best.distance = std::hypot(p.x - polyline[0].x, p.y - polyline[0].y);
    return best;
  }
  const std::size_t segments = polyline.size() - 1;
  from_segment = std::min(from_segment, segments - 1);
  to_segment = std::clamp(to_segment, from_segment + 1, segments);
  for (std::size_t i = from_segment; i < to_segment; ++i) {
    const Vec2& a = polyline[i];
    const Vec2& b = polyline[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q{a.x + t * dx, a.y + t * dy};
    const double d = std::hypot(p.x - q.x, p.y - q.y);
    if (d < best.distance) best = {q, i, t, d};
  }
  return best;
}

LookaheadPoint find_lookahead_point(const std::vector<Vec2>& polyline, const Vec2& p,
                                    const Projection& projection, double lookahead) {
  if (polyline.size() < 2) return {polyline.empty() ? p : polyline.back(), 0, true};
  // Walk forward from the projection; the first segment whose far end is at least `lookahead`
  // from p holds the intersection of the circle (p, lookahead) with it.
  for (std::size_t i = projection.segment; i + 1 < polyline.size(); ++i) {
    const Vec2 a = i == projection.segment ? projection.point : polyline[i];
    const Vec2& b = polyline[i + 1];
    if (std::hypot(b.x - p.x, b.y - p.y) < lookahead) continue;
    // Solve |a + s (b - a) - p| = L for the largest s in [0, 1] (the forward crossing).
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double fx = a.x - p.x, fy = a.y - p.y;
    const double qa = dx * dx + dy * dy;
    const double qb = 2.0 * (fx * dx + fy * dy);
    const double qc = fx * fx + fy * fy - lookahead * lookahead;
    const double disc = std::max(0.0, qb * qb - 4.0 * qa * qc);
    const double s = qa > 0.0 ? std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0) : 1.0;
    return {{a.x + s * dx, a.y + s * dy}, i, false};
  }
  return {polyline.back(), polyline.size() - 2, true};
}

double curvature_to_point(const Pose2D& pose, const Vec2& point) {
  const double dx = point.x - pose.x, dy = point.y - pose.y;
  const double lateral = -std::sin(pose.yaw) * dx + std::cos(pose.yaw) * dy;
  const double l2 = dx * dx + dy * dy;
  return l2 > 1e-12 ? 2.0 * lateral / l2 : 0.0;
}

double curvature_regulated_speed(double speed, double curvature, double min_radius) {
  const double radius = std::abs(curvature) > 1e-9 ? 1.0 / std::abs(curvature)
                                                   : std::numeric_limits<double>::infinity();
  return radius < min_radius ? speed * radius / min_radius : speed;
}

double proximity_regulated_speed(double speed, double obstacle_distance,
                                 const PursuitConfig& config) {
  if (obstacle_distance >= config.proximity_distance) return speed;
  const double scale =
      std::clamp(config.proximity_gain * obstacle_distance / config.proximity_distance, 0.0, 1.0);
  return speed * scale;
}

double braking_distance(double speed, double decel) {
  return speed * speed / (2.0 * decel);
}

double approach_speed_limit(double distance, double decel) {
  return std::sqrt(2.0 * decel * std::max(0.0, distance));
}

double rate_limit(double current, double target, double max_delta) {
  return current + std::clamp(target - current, -max_delta, max_delta);
}

double remaining_length(const std::vector<Vec2>& polyline, const Projection& projection) {
  if (polyline.size() < 2) return 0.0;
  const Vec2& end = polyline[projection.segment + 1];
  double length = std::hypot(end.x - projection.point.x, end.y - projection.point.y);
  for (std::size_t i = projection.segment + 1; i + 1 < polyline.size(); ++i) {
    length += std::hypot(polyline[i + 1].x - polyline[i].x, polyline[i + 1].y - polyline[i].y);
  }
  return length;
}

}  // namespace pursuit

PathFollower::PathFollower(PursuitConfig config) : config_(config) {}

void PathFollower::set_path(const TimedPath& path) {
  path_ = path;
  runs_.clear();
  run_ = 0;
  segment_ = 0;
  lookahead_.reset();
  const auto& pts = path.points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec2 p{pts[i].pose.x, pts[i].pose.y};
    if (!runs_.empty()) {
      const Vec2& last = runs_.back().polyline.back();
      const double dx = p.x - last.x, dy = p.y - last.y;
      if (std::hypot(dx, dy) < 1e-6) continue;  // a repeated point (a cusp or a wait)
      // The direction of the segment: against the heading means driving backwards.
      const double along = dx * std::cos(pts[i].pose.yaw) + dy * std::sin(pts[i].pose.yaw);
      const double direction = along < 0.0 || (along == 0.0 && pts[i].speed < 0.0) ? -1.0 : 1.0;
      Run& run = runs_.back();
      if (run.polyline.size() == 1) {
        run.direction = direction;
      } else if (direction != run.direction) {
        runs_.push_back({{last}, {run.speeds.back()}, {}, direction});  // a cusp starts a new run
      }
    } else {
      runs_.push_back({});
    }
    runs_.back().polyline.push_back(p);
    runs_.back().speeds.push_back(std::abs(pts[i].speed));
  }
  if (!runs_.empty() && runs_.back().polyline.size() < 2) {
    // A path of one point: drive straight to it.
    runs_.back().polyline.insert(runs_.back().polyline.begin(), runs_.back().polyline.front());
    runs_.back().speeds.push_back(0.0);
  }
  for (Run& run : runs_) {
    run.arc.assign(1, 0.0);
    for (std::size_t i = 1; i < run.polyline.size(); ++i) {
      const Vec2& a = run.polyline[i - 1];
      const Vec2& b = run.polyline[i];
      run.arc.push_back(run.arc.back() + std::hypot(b.x - a.x, b.y - a.y));
    }
  }
  status_ = runs_.empty() ? Status::kIdle : Status::kTracking;
}

void PathFollower::stop() {
  if (status_ == Status::kTracking) status_ = Status::kStopping;
}

// remaining_length() from the precomputed arc lengths: O(1) per update.
double PathFollower::run_remaining(const Run& run, const pursuit::Projection& projection) {
  const std::size_t i = projection.segment;
  const double along = run.arc[i] + projection.t * (run.arc[i + 1] - run.arc[i]);
  return run.arc.back() - along;
}

VelocityCommand PathFollower::update(const Pose2D& pose, double speed, double dt,
                                     double obstacle_distance) {
  using namespace pursuit;
  if (status_ == Status::kIdle || status_ == Status::kReached || status_ == Status::kStopped) {
    last_speed_ = 0.0;
    return {};
  }
  const Vec2 position{pose.x, pose.y};
  if (status_ == Status::kStopping) {
    // Brake at max_decel along the current arc: the halt comes within v^2 / (2 a).
    last_speed_ = rate_limit(last_speed_, 0.0, config_.max_decel * dt);
    if (std::abs(last_speed_) < 1e-6) {
      last_speed_ = 0.0;
      status_ = Status::kStopped;
      return {};
    }
    return {last_speed_, std::clamp(std::abs(last_speed_) * last_curvature_, -config_.max_turn_rate,
                                    config_.max_turn_rate)};
  }

  Run* run = &runs_[run_];
  // Search a window ahead of the last progress only, so a path that passes near itself does
  // not make the robot skip ahead.
  std::size_t window_end = segment_ + 1;
  while (window_end + 1 < run->polyline.size() &&
         run->arc[window_end] - run->arc[segment_] < 2.0 * config_.max_lookahead + 1.0) {
    ++window_end;
  }
  Projection projection = project_onto(run->polyline, position, segment_, window_end + 1);
  remaining_ = run_remaining(*run, projection);
  if (remaining_ <= config_.goal_tolerance) {
    if (run_ + 1 < runs_.size() && std::abs(last_speed_) < 0.2) {
      ++run_;  // at a cusp, nearly halted: drive the next run
      segment_ = 0;
      run = &runs_[run_];
      projection = project_onto(run->polyline, position, 0, 1);
      remaining_ = run_remaining(*run, projection);
    } else if (run_ + 1 == runs_.size()) {
      status_ = Status::kReached;
      last_speed_ = 0.0;
      return {};
    }
  }
  segment_ = projection.segment;
  cross_track_error_ = projection.distance;
  const double this_run = remaining_;
  for (std::size_t r = run_ + 1; r < runs_.size(); ++r) remaining_ += runs_[r].arc.back();

  const LookaheadPoint target =
      find_lookahead_point(run->polyline, position, projection, lookahead_distance(speed, config_));
  lookahead_ = target.point;
  Pose2D motion_frame = pose;
  if (run->direction < 0.0) motion_frame.yaw += M_PI;
  const double curvature = curvature_to_point(motion_frame, target.point);

  const double path_speed = run->speeds[segment_ + 1] > 0.0
                                ? std::max(run->speeds[segment_], run->speeds[segment_ + 1])
                                : run->speeds[segment_];
  double v = std::min(path_speed > 0.0 ? path_speed : config_.desired_speed, config_.max_speed);
  v = curvature_regulated_speed(v, curvature, config_.regulation_min_radius);
  v = proximity_regulated_speed(v, obstacle_distance, config_);
  v = std::max(v, config_.min_approach_speed);
  // Stop at the end of the run (the goal or a cusp) within the braking distance.
  v = std::min(
      v, std::max(approach_speed_limit(this_run - config_.goal_tolerance * 0.5, config_.max_decel),
                  config_.min_approach_speed));
  if (std::abs(curvature) * v > config_.max_turn_rate) {
    v = config_.max_turn_rate / std::abs(curvature);  // keep the arc, slow down to turn
  }
  const double signed_target = run->direction * v;
  const bool speeding_up =
      std::abs(signed_target) > std::abs(last_speed_) && signed_target * last_speed_ >= 0.0;
  last_speed_ = rate_limit(last_speed_, signed_target,
                           (speeding_up ? config_.max_accel : config_.max_decel) * dt);
  last_curvature_ = curvature;
  const double turn =
      std::clamp(std::abs(last_speed_) * curvature, -config_.max_turn_rate, config_.max_turn_rate);
  return {last_speed_, turn};
}

}  // namespace digfleet::sim2d
