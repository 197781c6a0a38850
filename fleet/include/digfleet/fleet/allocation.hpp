#pragma once
// Task allocation as pure functions: which robots a command addresses, what each robot bids for
// a goal (its cost to reach it, as Open-RMF's dispatcher asks every fleet adapter for), and who
// wins. The coordinator evaluates the bids from each robot's last reported state.

#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/interpreter/grammar.hpp"

namespace digfleet::fleet {

struct AllocationConfig {
  double pointing_tolerance = 0.35;  // rad, a robot counts as pointed at within this of the ray
  double pointing_max_range = 30.0;  // m
  double turn_rate = 1.5;            // rad/s, for the turning part of a bid
  double busy_penalty_s = 30.0;      // s added to a busy robot's bid (prefer free robots)
};

// What the allocator needs to know about a robot.
struct Candidate {
  std::string robot_id;
  Pose2D pose;
  double max_speed = 1.0;  // m/s
  bool alive = true;
  bool busy = false;         // executing a task
  double remaining_s = 0.0;  // s left on its current task (busy robots)
};

// The cost (s) for a robot to reach `goal`: straight-line distance / speed plus the turns at
// both ends / turn_rate, plus the busy penalty and remaining time when busy. Pure.
double bid_cost(const Candidate& robot, const Pose2D& goal, const AllocationConfig& config = {});

// The robot nearest to the user's pointing ray (from `user` along `yaw`): the smallest angle
// between the ray and the robot within the tolerance, ties to the nearer robot. Pure.
std::optional<std::string> pointed_robot(const Pose2D& user, double yaw,
                                         const std::vector<Candidate>& robots,
                                         const AllocationConfig& config = {});

// The index of the lowest bid among alive robots (ties: the first); nothing when none. Pure.
std::optional<size_t> lowest_bid(const std::vector<double>& bids,
                                 const std::vector<Candidate>& robots);

}  // namespace digfleet::fleet
