#include "digfleet/planner/traffic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "digfleet/planner/timing.hpp"

namespace digfleet::planner {
namespace {

using Samples = TrafficSchedule::Samples;

Samples sample(const ScheduledPath& p, double dt) {
  Samples s;
  s.robot_id = p.path.robot_id;
  s.radius = p.footprint_radius;
  s.offset = static_cast<int>(std::lround(p.start_time_s / dt));
  const int n = static_cast<int>(std::ceil(p.path.duration_s() / dt)) + 1;
  s.pos.reserve(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Pose2D q = pose_at(p.path, k * dt);
    s.pos.push_back({q.x, q.y});
  }
  if (s.pos.empty()) s.pos.push_back({});
  s.lo = s.hi = s.pos.front();
  for (const Vec2& v : s.pos) {
    s.lo = {std::min(s.lo.x, v.x), std::min(s.lo.y, v.y)};
    s.hi = {std::max(s.hi.x, v.x), std::max(s.hi.y, v.y)};
  }
  for (const PathPoint& q : p.path.points) s.max_speed = std::max(s.max_speed, std::abs(q.speed));
  return s;
}

Vec2 at(const Samples& s, int k) {
  if (k <= s.offset) return s.pos.front();
  return s
      .pos[static_cast<size_t>(std::min<int>(k - s.offset, static_cast<int>(s.pos.size()) - 1))];
}

std::optional<Conflict> check(const Samples& a, const Samples& b, const ScheduleConfig& c) {
  const double gap =
      a.radius + b.radius + c.safety_margin + 0.5 * (a.max_speed + b.max_speed) * c.time_step_s;
  if (a.lo.x - gap > b.hi.x || b.lo.x - gap > a.hi.x || a.lo.y - gap > b.hi.y ||
      b.lo.y - gap > a.hi.y) {
    return std::nullopt;  // the swept boxes never come within the gap
  }
  const int last = std::max(a.offset + static_cast<int>(a.pos.size()),
                            b.offset + static_cast<int>(b.pos.size()));
  for (int k = 0; k <= last; ++k) {
    const Vec2 pa = at(a, k);
    const Vec2 pb = at(b, k);
    const double dx = pa.x - pb.x;
    const double dy = pa.y - pb.y;
    if (dx * dx + dy * dy < gap * gap) {
      return Conflict{a.robot_id, b.robot_id, k * c.time_step_s, pa, pb, std::hypot(dx, dy)};
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<Conflict> find_conflict(const ScheduledPath& a, const ScheduledPath& b,
                                      const ScheduleConfig& config) {
  return check(sample(a, config.time_step_s), sample(b, config.time_step_s), config);
}

TimedPath delay_start(const TimedPath& path, double wait_s) {
  TimedPath out = path;
  if (wait_s <= 0.0 || out.points.empty()) return out;
  for (PathPoint& p : out.points) p.time_s += wait_s;
  PathPoint first = path.points.front();
  first.speed = 0.0;
  out.points.insert(out.points.begin(), first);
  return out;
}

TrafficSchedule::TrafficSchedule(ScheduleConfig config) : config_(config) {}

std::optional<Conflict> TrafficSchedule::conflict_with_all(const Samples& candidate) const {
  std::optional<Conflict> first;
  for (const Samples& other : samples_) {
    if (other.robot_id == candidate.robot_id) continue;
    auto c = check(candidate, other, config_);
    if (c && (!first || c->time_s < first->time_s)) first = std::move(c);
  }
  return first;
}

std::optional<Conflict> TrafficSchedule::first_conflict(const ScheduledPath& candidate) const {
  return conflict_with_all(sample(candidate, config_.time_step_s));
}

Result<TrafficSchedule::Negotiation> TrafficSchedule::negotiate(const ScheduledPath& candidate) {
  Samples s = sample(candidate, config_.time_step_s);
  const int base = s.offset;
  const int step =
      std::max(1, static_cast<int>(std::lround(config_.wait_step_s / config_.time_step_s)));
  const int most = static_cast<int>(std::lround(config_.max_wait_s / config_.time_step_s));
  std::vector<std::string> yielded;
  std::optional<Conflict> last;
  for (int wait = 0; wait <= most; wait += step) {
    s.offset = base + wait;
    last = conflict_with_all(s);
    if (!last) {
      Negotiation out;
      out.accepted = candidate;
      const double wait_s = wait * config_.time_step_s;
      out.accepted.path = delay_start(candidate.path, wait_s);
      if (wait > 0) {
        out.wait = Wait{candidate.path.robot_id, yielded,
                        candidate.path.empty() ? Pose2D{} : candidate.path.points.front().pose,
                        candidate.start_time_s, wait_s};
      }
      put(out.accepted);
      return out;
    }
    if (std::find(yielded.begin(), yielded.end(), last->robot_b) == yielded.end()) {
      yielded.push_back(last->robot_b);
    }
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, " at t = %.2f s near (%.2f, %.2f) even after waiting %.1f s",
                last->time_s, last->where_a.x, last->where_a.y, config_.max_wait_s);
  return Error{"conflict unresolved: robot '" + candidate.path.robot_id + "' meets robot '" +
               last->robot_b + "'" + buf};
}

void TrafficSchedule::put(const ScheduledPath& path) {
  remove(path.path.robot_id);
  entries_.push_back(path);
  samples_.push_back(sample(path, config_.time_step_s));
}

bool TrafficSchedule::remove(const std::string& robot_id) {
  for (size_t i = 0; i < entries_.size(); ++i) {
    if (entries_[i].path.robot_id == robot_id) {
      entries_.erase(entries_.begin() + static_cast<std::ptrdiff_t>(i));
      samples_.erase(samples_.begin() + static_cast<std::ptrdiff_t>(i));
      return true;
    }
  }
  return false;
}

}  // namespace digfleet::planner
