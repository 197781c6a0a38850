#include "digfleet/fleet/allocation.hpp"

#include <cmath>
#include <numbers>

namespace digfleet::fleet {
namespace {

double wrap(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a <= 0.0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

}  // namespace

double bid_cost(const Candidate& robot, const Pose2D& goal, const AllocationConfig& config) {
  const double dx = goal.x - robot.pose.x;
  const double dy = goal.y - robot.pose.y;
  const double distance = std::hypot(dx, dy);
  const double speed = robot.max_speed > 0.0 ? robot.max_speed : 1.0;
  double turn = 0.0;
  if (distance > 1e-6) {
    const double heading = std::atan2(dy, dx);
    turn = std::abs(wrap(heading - robot.pose.yaw)) + std::abs(wrap(goal.yaw - heading));
  } else {
    turn = std::abs(wrap(goal.yaw - robot.pose.yaw));
  }
  double cost = distance / speed + turn / config.turn_rate;
  if (robot.busy) cost += config.busy_penalty_s + robot.remaining_s;
  return cost;
}

std::optional<std::string> pointed_robot(const Pose2D& user, double yaw,
                                         const std::vector<Candidate>& robots,
                                         const AllocationConfig& config) {
  std::optional<std::string> best;
  double best_angle = 0.0;
  double best_distance = 0.0;
  for (const Candidate& r : robots) {
    if (!r.alive) continue;
    const double dx = r.pose.x - user.x;
    const double dy = r.pose.y - user.y;
    const double distance = std::hypot(dx, dy);
    if (distance < 1e-6 || distance > config.pointing_max_range) continue;
    const double angle = std::abs(wrap(std::atan2(dy, dx) - yaw));
    if (angle > config.pointing_tolerance) continue;
    const bool better = !best || angle < best_angle - 1e-9 ||
                        (std::abs(angle - best_angle) <= 1e-9 && distance < best_distance);
    if (better) {
      best = r.robot_id;
      best_angle = angle;
      best_distance = distance;
    }
  }
  return best;
}

std::optional<size_t> lowest_bid(const std::vector<double>& bids,
                                 const std::vector<Candidate>& robots) {
  std::optional<size_t> best;
  for (size_t i = 0; i < bids.size() && i < robots.size(); ++i) {
    if (!robots[i].alive || !std::isfinite(bids[i])) continue;
    if (!best || bids[i] < bids[*best]) best = i;
  }
  return best;
}

}  // namespace digfleet::fleet
