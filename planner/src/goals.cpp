#include "digfleet/planner/goals.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

namespace digfleet::planner {
namespace {

constexpr std::array<std::pair<Action, std::string_view>, 7> kNames{{
    {Action::kApproach, "approach"},
    {Action::kBackAway, "back_away"},
    {Action::kMoveLateral, "move_lateral"},
    {Action::kTurn, "turn"},
    {Action::kFollow, "follow"},
    {Action::kGoTo, "go_to"},
    {Action::kStop, "stop"},
}};

double pick(double requested, double fallback) {
  return requested > 0.0 ? requested : fallback;
}

}  // namespace

double wrap_angle(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle, kTwoPi);
  if (a <= -std::numbers::pi) a += kTwoPi;
  if (a > std::numbers::pi) a -= kTwoPi;
  return a;
}

std::string_view action_name(Action action) {
  for (const auto& [a, name] : kNames) {
    if (a == action) return name;
  }
  return "unknown";
}

Result<Action> parse_action(const std::string& name) {
  for (const auto& [a, n] : kNames) {
    if (n == name) return a;
  }
  if (name == "move_left" || name == "move_right") return Action::kMoveLateral;
  if (name == "turn_around") return Action::kTurn;
  return Error{"unknown action '" + name +
               "' (expected approach, back_away, move_lateral, turn, follow, go_to or stop)"};
}

Result<Side> parse_side(const std::string& name) {
  if (name == "left" || name == "move_left") return Side::kLeft;
  if (name == "right" || name == "move_right") return Side::kRight;
  return Error{"unknown side '" + name + "' (expected left or right)"};
}

std::vector<Action> all_actions() {
  std::vector<Action> out;
  for (const auto& entry : kNames) out.push_back(entry.first);
  return out;
}

Pose2D resolve_goal_rule(const GoalRequest& r, const GoalConfig& c) {
  const double scale = r.distance_scale;
  // Unit vector from the user to the robot; the user's heading when they coincide.
  double ux = r.robot.x - r.user.x;
  double uy = r.robot.y - r.user.y;
  const double len = std::hypot(ux, uy);
  if (len > 1e-9) {
    ux /= len;
    uy /= len;
  } else {
    ux = std::cos(r.user.yaw);
    uy = std::sin(r.user.yaw);
  }
  const double facing_user = std::atan2(-uy, -ux);
  switch (r.action) {
    case Action::kApproach: {
      const double d = pick(r.distance, c.approach_distance) * scale;
      return {r.user.x + d * ux, r.user.y + d * uy, facing_user};
    }
    case Action::kBackAway: {
      const double d = pick(r.distance, c.back_away_distance) * scale;
      return {r.robot.x + d * ux, r.robot.y + d * uy, facing_user};
    }
    case Action::kMoveLateral: {
      const double d = pick(r.distance, c.lateral_distance) * scale;
      const double side_yaw = r.user.yaw + (r.side == Side::kLeft ? 0.5 : -0.5) * std::numbers::pi;
      return {r.robot.x + d * std::cos(side_yaw), r.robot.y + d * std::sin(side_yaw), r.robot.yaw};
    }
    case Action::kTurn: {
      const double angle = r.angle != 0.0 ? r.angle : c.turn_angle;
      return {r.robot.x, r.robot.y, wrap_angle(r.robot.yaw + angle)};
    }
    case Action::kFollow: {
      // At the following distance on the robot's side of the user, facing them: the robot never
      // has to pass the user to get there, and while the user walks away it trails behind.
      const double d = pick(r.distance, c.follow_distance) * scale;
      return {r.user.x + d * ux, r.user.y + d * uy, facing_user};
    }
    case Action::kGoTo: {
      const double range = pick(r.max_range, c.pointing_max_range);
      return {r.user.x + range * std::cos(r.pointing_yaw),
              r.user.y + range * std::sin(r.pointing_yaw), wrap_angle(r.pointing_yaw)};
    }
    case Action::kStop:
      return r.robot;
  }
  return r.robot;
}

Result<Goal> resolve_goal(const GoalRequest& request, const MapGeometry& map,
                          const GoalConfig& config) {
  Goal goal;
  goal.action = request.action;
  goal.moves_with_user = request.action == Action::kFollow;
  goal.pose = resolve_goal_rule(request, config);
  if (request.action == Action::kStop) return goal;
  if (request.action == Action::kGoTo) {
    const double range = pick(request.max_range, config.pointing_max_range);
    const double reach = map.ray_cast({request.user.x, request.user.y}, request.pointing_yaw, range,
                                      config.footprint_radius);
    goal.pose.x = request.user.x + reach * std::cos(request.pointing_yaw);
    goal.pose.y = request.user.y + reach * std::sin(request.pointing_yaw);
  }
  const Vec2 p{goal.pose.x, goal.pose.y};
  const auto free = map.nearest_free(p, config.footprint_radius, config.max_goal_shift);
  if (!free) {
    char where[96];
    std::snprintf(where, sizeof where, "(%.2f, %.2f)", p.x, p.y);
    return Error{std::string("goal refused: ") + std::string(action_name(request.action)) +
                 " goal " + where + " is inside an obstacle, no free pose within " +
                 std::to_string(config.max_goal_shift) + " m"};
  }
  goal.shift = std::hypot(free->x - p.x, free->y - p.y);
  goal.moved = goal.shift > 0.0;
  goal.pose.x = free->x;
  goal.pose.y = free->y;
  return goal;
}

}  // namespace digfleet::planner
