#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "digfleet/planner/goals.hpp"

namespace digfleet::planner {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-9;  // m and rad: the rules are closed-form

struct RuleCase {
  std::string name;
  GoalRequest request;
  Pose2D expected;
};

// User at the origin facing +x unless stated; robot at (3, 0) facing -x (towards the user).
GoalRequest req(Action a, Pose2D user, Pose2D robot) {
  GoalRequest r;
  r.action = a;
  r.user = user;
  r.robot = robot;
  return r;
}

std::vector<RuleCase> rule_table() {
  const Pose2D user{0.0, 0.0, 0.0};
  const Pose2D robot{3.0, 0.0, kPi};
  std::vector<RuleCase> t;
  GoalRequest far = req(Action::kApproach, user, {5.0, 0.0, kPi});
  t.push_back({"approach_stops_three_metres_away_facing_user", far, {3.0, 0.0, kPi}});
  GoalRequest up = req(Action::kApproach, user, {0.0, 8.0, 0.0});
  up.distance_scale = 2.0;  // go-up doubles the stand-off
  t.push_back({"approach_with_go_up_doubles_stand_off", up, {0.0, 6.0, -0.5 * kPi}});
  t.push_back({"back_away_moves_away_along_user_line",
               req(Action::kBackAway, user, robot),
               {4.0, 0.0, kPi}});
  GoalRequest down = req(Action::kBackAway, user, robot);
  down.distance_scale = 0.5;
  t.push_back({"back_away_with_go_down_halves_distance", down, {3.5, 0.0, kPi}});
  GoalRequest left = req(Action::kMoveLateral, user, robot);
  left.side = Side::kLeft;
  t.push_back({"move_left_shifts_to_users_left", left, {3.0, 1.0, kPi}});
  GoalRequest right = req(Action::kMoveLateral, {0.0, 0.0, 0.5 * kPi}, robot);
  right.side = Side::kRight;  // user faces +y: their right is +x
  right.distance = 2.0;
  t.push_back({"move_right_uses_users_frame_and_distance", right, {5.0, 0.0, kPi}});
  t.push_back({"turn_around_turns_in_place_half_circle",
               req(Action::kTurn, user, {3.0, 0.0, 0.5 * kPi}),
               {3.0, 0.0, -0.5 * kPi}});
  // User at (2, 2), robot at (3, 0): 1.5 m from the user towards the robot, facing the user.
  t.push_back({"follow_keeps_the_distance_on_the_robots_side",
               req(Action::kFollow, {2.0, 2.0, 0.5 * kPi}, robot),
               {2.0 + 1.5 / std::sqrt(5.0), 2.0 - 3.0 / std::sqrt(5.0), std::atan2(2.0, -1.0)}});
  GoalRequest point = req(Action::kGoTo, user, robot);
  point.pointing_yaw = 0.5 * kPi;
  point.max_range = 5.0;
  t.push_back({"go_to_without_obstacle_reaches_max_range", point, {0.0, 5.0, 0.5 * kPi}});
  t.push_back({"stop_holds_current_pose", req(Action::kStop, user, robot), robot});
  t.push_back({"approach_from_the_users_position_uses_user_heading",
               req(Action::kApproach, {1.0, 1.0, kPi}, {1.0, 1.0, 0.0}),
               {-2.0, 1.0, 0.0}});
  return t;
}

class GoalRule : public ::testing::TestWithParam<RuleCase> {};

TEST_P(GoalRule, GivesExpectedPose) {
  const RuleCase& c = GetParam();
  const Pose2D g = resolve_goal_rule(c.request);
  EXPECT_NEAR(g.x, c.expected.x, kTol);
  EXPECT_NEAR(g.y, c.expected.y, kTol);
  EXPECT_NEAR(wrap_angle(g.yaw - c.expected.yaw), 0.0, kTol);
}

INSTANTIATE_TEST_SUITE_P(Table, GoalRule, ::testing::ValuesIn(rule_table()),
                         [](const auto& info) { return info.param.name; });

TEST(GoalActions, NamesRoundTripAndMatchInterpreter) {
  for (Action a : all_actions()) {
    const auto parsed = parse_action(std::string(action_name(a)));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, a);
  }
  EXPECT_EQ(action_name(Action::kMoveLateral), "move_lateral");
  EXPECT_EQ(action_name(Action::kGoTo), "go_to");
  const auto unknown = parse_action("dance");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message,
            "unknown action 'dance' (expected approach, back_away, move_lateral, turn, follow, "
            "go_to or stop)");
  const auto side = parse_side("right");
  ASSERT_TRUE(side.ok());
  EXPECT_EQ(*side, Side::kRight);
  EXPECT_FALSE(parse_side("up").ok());
}

MapGeometry room_with_wall() {
  MapDescription m;
  m.min_corner = {-10.0, -10.0};
  m.max_corner = {10.0, 10.0};
  m.walls.push_back({"east", {4.0, -5.0}, {4.0, 5.0}, 0.2});
  auto g = MapGeometry::build(m);
  EXPECT_TRUE(g.ok());
  return std::move(g).value();
}

TEST(GoalOnMap, PointingRayIsCutAtTheFirstObstacle) {
  const MapGeometry map = room_with_wall();
  GoalRequest r = req(Action::kGoTo, {0.0, 0.0, 0.0}, {-2.0, 0.0, 0.0});
  r.pointing_yaw = 0.0;
  const auto goal = resolve_goal(r, map);
  ASSERT_TRUE(goal.ok()) << goal.error().message;
  EXPECT_NEAR(goal->pose.x, 3.6, 0.011);  // wall face at 3.9, footprint 0.3 m, 1 cm steps
  EXPECT_NEAR(goal->pose.y, 0.0, kTol);
  EXPECT_GE(map.clearance({goal->pose.x, goal->pose.y}), 0.3);
}

TEST(GoalOnMap, GoalInsideWallIsMovedToNearestFreePose) {
  const MapGeometry map = room_with_wall();
  // Back away from the user at (2, 0) pushes the robot at (3, 0) into the wall at x = 4.
  GoalRequest r = req(Action::kBackAway, {2.0, 0.0, 0.0}, {3.0, 0.0, kPi});
  const auto goal = resolve_goal(r, map);
  ASSERT_TRUE(goal.ok()) << goal.error().message;
  EXPECT_TRUE(goal->moved);
  EXPECT_GE(map.clearance({goal->pose.x, goal->pose.y}), 0.3);
  EXPECT_NEAR(goal->shift, 0.4, 0.1 + 1e-9);  // to x = 3.6 or 4.4: grid 0.1 m
  EXPECT_NEAR(goal->pose.y, 0.0, 0.1 + 1e-9);
}

TEST(GoalOnMap, GoalDeepInObstacleIsRefusedWithReason) {
  MapDescription m;
  m.min_corner = {-10.0, -10.0};
  m.max_corner = {10.0, 10.0};
  m.polygons.push_back({"block", {{2.0, -3.0}, {8.0, -3.0}, {8.0, 3.0}, {2.0, 3.0}}});
  const auto map = MapGeometry::build(m);
  ASSERT_TRUE(map.ok());
  GoalRequest r = req(Action::kBackAway, {0.0, 0.0, 0.0}, {1.0, 0.0, kPi});
  r.distance = 4.0;  // (5, 0): 3 m from free space
  const auto goal = resolve_goal(r, *map);
  ASSERT_FALSE(goal.ok());
  EXPECT_EQ(goal.error().message,
            "goal refused: back_away goal (5.00, 0.00) is inside an obstacle, no free pose "
            "within 1.000000 m");
}

TEST(GoalOnMap, FollowGoalMovesWithUser) {
  const MapGeometry map = room_with_wall();
  const auto goal = resolve_goal(req(Action::kFollow, {0.0, 0.0, 0.0}, {-3.0, 0.0, 0.0}), map);
  ASSERT_TRUE(goal.ok());
  EXPECT_TRUE(goal->moves_with_user);
  EXPECT_NEAR(goal->pose.x, -1.5, kTol);
}

}  // namespace
}  // namespace digfleet::planner
