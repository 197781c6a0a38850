#include "digfleet/planner/timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "digfleet/planner/goals.hpp"

namespace digfleet::planner {
namespace {

constexpr double kSamePosition = 1e-6;  // m: closer consecutive poses are a turn in place

// Times one run of drive segments between points [first, last] that starts and ends at rest.
void time_run(const std::vector<Pose2D>& poses, size_t first, size_t last, double sign,
              const TimingConfig& c, TimedPath& out) {
  const size_t m = last - first;  // segments
  std::vector<double> ds(m), cap(m), v(m + 1, 0.0);
  for (size_t k = 0; k < m; ++k) {
    const Pose2D& a = poses[first + k];
    const Pose2D& b = poses[first + k + 1];
    ds[k] = std::hypot(b.x - a.x, b.y - a.y);
    const double curvature = std::abs(wrap_angle(b.yaw - a.yaw)) / ds[k];
    cap[k] = c.max_speed;
    if (curvature > 1e-9) {
      cap[k] = std::min(
          {cap[k], c.max_angular_speed / curvature, std::sqrt(c.max_lateral_accel / curvature)});
    }
  }
  for (size_t k = 1; k < m; ++k) v[k] = std::min(cap[k - 1], cap[k]);
  for (size_t k = 0; k < m; ++k) {
    v[k + 1] = std::min(v[k + 1], std::sqrt(v[k] * v[k] + 2.0 * c.max_accel * ds[k]));
  }
  for (size_t k = m; k-- > 0;) {
    v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * c.max_accel * ds[k]));
  }
  double t = out.points.back().time_s;
  for (size_t k = 0; k < m; ++k) {
    const double sum = v[k] + v[k + 1];
    t += sum > 1e-12 ? 2.0 * ds[k] / sum : trapezoid_duration(ds[k], c.max_speed, c.max_accel);
    out.points.push_back({poses[first + k + 1], t, sign * v[k + 1]});
  }
}

// +1 when the motion from a to b goes along the heading, -1 when it goes against it.
double drive_sign(const Pose2D& a, const Pose2D& b) {
  const double mid = a.yaw + 0.5 * wrap_angle(b.yaw - a.yaw);
  return (b.x - a.x) * std::cos(mid) + (b.y - a.y) * std::sin(mid) >= 0.0 ? 1.0 : -1.0;
}

}  // namespace

double trapezoid_duration(double distance, double max_speed, double max_accel) {
  if (distance <= 0.0) return 0.0;
  const double ramp = max_speed * max_speed / max_accel;  // accelerate + decelerate distance
  if (distance <= ramp) return 2.0 * std::sqrt(distance / max_accel);  // triangular
  return 2.0 * max_speed / max_accel + (distance - ramp) / max_speed;
}

double path_length(const std::vector<Pose2D>& poses) {
  double sum = 0.0;
  for (size_t i = 1; i < poses.size(); ++i) {
    sum += std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
  }
  return sum;
}

TimedPath time_path(const std::vector<Pose2D>& poses, const TimingConfig& c) {
  TimedPath out;
  if (poses.empty()) return out;
  out.points.push_back({poses.front(), 0.0, 0.0});
  size_t i = 0;
  while (i + 1 < poses.size()) {
    const Pose2D& a = poses[i];
    const Pose2D& b = poses[i + 1];
    if (std::hypot(b.x - a.x, b.y - a.y) < kSamePosition) {
      const double turn = std::abs(wrap_angle(b.yaw - a.yaw));
      const double t = out.points.back().time_s +
                       trapezoid_duration(turn, c.max_angular_speed, c.max_angular_accel);
      out.points.push_back({b, t, 0.0});
      ++i;
      continue;
    }
    // The run continues while segments drive in the same direction.
    const double sign = drive_sign(a, b);
    size_t j = i + 1;
    while (j + 1 < poses.size()) {
      const Pose2D& p = poses[j];
      const Pose2D& q = poses[j + 1];
      if (std::hypot(q.x - p.x, q.y - p.y) < kSamePosition || drive_sign(p, q) != sign) break;
      ++j;
    }
    time_run(poses, i, j, sign, c, out);
    i = j;
  }
  return out;
}

Pose2D pose_at(const TimedPath& path, double t) {
  if (path.points.empty()) return {};
  if (t <= path.points.front().time_s) return path.points.front().pose;
  if (t >= path.points.back().time_s) return path.points.back().pose;
  const auto it = std::upper_bound(path.points.begin(), path.points.end(), t,
                                   [](double time, const PathPoint& p) { return time < p.time_s; });
  const PathPoint& b = *it;
  const PathPoint& a = *(it - 1);
  const double span = b.time_s - a.time_s;
  const double u = span > 0.0 ? (t - a.time_s) / span : 1.0;
  return {a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
          wrap_angle(a.pose.yaw + u * wrap_angle(b.pose.yaw - a.pose.yaw))};
}

}  // namespace digfleet::planner
