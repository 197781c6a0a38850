#include <gtest/gtest.h>

#include <cmath>

#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"
#include "test_util.hpp"

namespace digfleet::sim2d {
namespace {

using namespace pursuit;

TEST(PursuitLaw, LookaheadScalesWithSpeedWithinItsClamp) {
  const PursuitConfig c;  // 1.2 s, [0.35, 1.5] m
  EXPECT_DOUBLE_EQ(lookahead_distance(0.0, c), 0.35);
  EXPECT_DOUBLE_EQ(lookahead_distance(0.5, c), 0.6);
  EXPECT_DOUBLE_EQ(lookahead_distance(-0.5, c), 0.6);
  EXPECT_DOUBLE_EQ(lookahead_distance(3.0, c), 1.5);
}

TEST(PursuitLaw, CurvatureToAPointIsTwiceTheLateralOffsetOverTheSquaredDistance) {
  EXPECT_DOUBLE_EQ(curvature_to_point({0, 0, 0}, {1, 0}), 0.0);
  EXPECT_DOUBLE_EQ(curvature_to_point({0, 0, 0}, {1, 1}), 1.0);    // 2 * 1 / 2
  EXPECT_DOUBLE_EQ(curvature_to_point({0, 0, 0}, {1, -1}), -1.0);  // turns right
  // A point on the circle of radius 2 centred at (0, 2) from the origin facing +x: kappa = 0.5.
  EXPECT_NEAR(curvature_to_point({0, 0, 0}, {2 * std::sin(0.7), 2 - 2 * std::cos(0.7)}), 0.5,
              1e-12);
  // Rotating the frame rotates the answer.
  EXPECT_NEAR(curvature_to_point({1, 1, M_PI / 2}, {0, 2}), 1.0, 1e-12);
}

TEST(PursuitLaw, CurvatureRegulationScalesSpeedBelowTheMinimumRadius) {
  EXPECT_DOUBLE_EQ(curvature_regulated_speed(1.0, 0.5, 0.9), 1.0);  // radius 2 m
  EXPECT_DOUBLE_EQ(curvature_regulated_speed(1.0, 2.0, 1.0), 0.5);  // radius 0.5 m
  EXPECT_DOUBLE_EQ(curvature_regulated_speed(1.0, -4.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(curvature_regulated_speed(1.0, 0.0, 1.0), 1.0);
}

TEST(PursuitLaw, ProximityRegulationScalesSpeedNearObstacles) {
  PursuitConfig c;
  c.proximity_distance = 1.0;
  c.proximity_gain = 1.0;
  EXPECT_DOUBLE_EQ(proximity_regulated_speed(0.8, 2.0, c), 0.8);
  EXPECT_DOUBLE_EQ(proximity_regulated_speed(0.8, 0.5, c), 0.4);
  EXPECT_DOUBLE_EQ(proximity_regulated_speed(0.8, 0.0, c), 0.0);
}

TEST(PursuitLaw, BrakingDistanceAndApproachSpeedAreInverse) {
  EXPECT_DOUBLE_EQ(braking_distance(1.0, 0.5), 1.0);  // v^2 / (2 a)
  EXPECT_DOUBLE_EQ(braking_distance(2.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(approach_speed_limit(2.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(approach_speed_limit(-1.0, 1.0), 0.0);
  EXPECT_NEAR(braking_distance(approach_speed_limit(0.7, 0.8), 0.8), 0.7, 1e-12);
}

TEST(PursuitLaw, RateLimitMovesAtMostMaxDelta) {
  EXPECT_DOUBLE_EQ(rate_limit(0.0, 1.0, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(rate_limit(0.0, -1.0, 0.1), -0.1);
  EXPECT_DOUBLE_EQ(rate_limit(0.95, 1.0, 0.1), 1.0);
}

TEST(PursuitLaw, LookaheadPointLiesOnThePathAtTheLookaheadDistance) {
  const std::vector<Vec2> path = {{0, 0}, {2, 0}, {2, 2}};
  const Vec2 robot{1.0, 0.1};
  const Projection p = project_onto(path, robot);
  EXPECT_EQ(p.segment, 0u);
  EXPECT_NEAR(p.point.x, 1.0, 1e-12);
  EXPECT_NEAR(p.distance, 0.1, 1e-12);
  const LookaheadPoint near = find_lookahead_point(path, robot, p, 0.5);
  EXPECT_EQ(near.segment, 0u);
  EXPECT_NEAR(std::hypot(near.point.x - robot.x, near.point.y - robot.y), 0.5, 1e-12);
  EXPECT_NEAR(near.point.y, 0.0, 1e-12);
  const LookaheadPoint corner = find_lookahead_point(path, robot, p, 1.5);
  EXPECT_EQ(corner.segment, 1u);
  EXPECT_NEAR(corner.point.x, 2.0, 1e-12);
  EXPECT_NEAR(std::hypot(corner.point.x - robot.x, corner.point.y - robot.y), 1.5, 1e-12);
  const LookaheadPoint end = find_lookahead_point(path, robot, p, 10.0);
  EXPECT_TRUE(end.at_end);
  EXPECT_DOUBLE_EQ(end.point.y, 2.0);
  EXPECT_NEAR(remaining_length(path, p), 3.0, 1e-12);
}

// Two arcs of radius 3 m (an S): left 90 degrees, then right 90 degrees.
TimedPath s_curve(double speed) {
  TimedPath path;
  path.robot_id = "r1";
  const double r = 3.0;
  const int n = 120;
  double t = 0.0;
  for (int i = 0; i <= n; ++i) {  // centre (2, 5): from (2, 2) counter-clockwise to (5, 5)
    const double a = -M_PI / 2 + (M_PI / 2) * i / n;
    path.points.push_back({{2 + r * std::cos(a), 5 + r * std::sin(a), a + M_PI / 2}, t, speed});
    t += r * (M_PI / 2) / n / speed;
  }
  for (int i = 1; i <= n; ++i) {  // centre (8, 5): from (5, 5) clockwise to (8, 8)
    const double a = M_PI - (M_PI / 2) * i / n;
    path.points.push_back({{8 + r * std::cos(a), 5 + r * std::sin(a), a - M_PI / 2}, t, speed});
    t += r * (M_PI / 2) / n / speed;
  }
  return path;
}

struct TrackingResult {
  double max_cross_track = 0.0;
  Pose2D final_pose;
  PathFollower::Status status = PathFollower::Status::kIdle;
  int collisions = 0;
};

TrackingResult track(const TimedPath& path, Pose2D start, double duration_s) {
  World world = test::make_world(test::empty_room(12.0, 10.0));
  const RobotId id = world.add_robot("r1", start, {}).value();
  PathFollower follower;
  follower.set_path(path);
  std::vector<Vec2> polyline;
  for (const PathPoint& p : path.points) polyline.push_back({p.pose.x, p.pose.y});
  TrackingResult result;
  const int steps = static_cast<int>(duration_s * 60);
  for (int i = 0; i < steps && follower.status() != PathFollower::Status::kReached; ++i) {
    const RobotState s = world.robot(id).value();
    const VelocityCommand c = follower.update(s.pose, s.speed, world.config().time_step_s, 10.0);
    EXPECT_TRUE(world.set_velocity(id, c.speed, c.turn_rate).ok());
    world.step();
    const RobotState after = world.robot(id).value();
    result.max_cross_track = std::max(
        result.max_cross_track, project_onto(polyline, {after.pose.x, after.pose.y}).distance);
  }
  const RobotState s = world.robot(id).value();
  result.final_pose = s.pose;
  result.status = follower.status();
  result.collisions = s.collisions;
  return result;
}

TEST(PathFollower, TracksACurvedPathWithCrossTrackErrorUnder10Cm) {
  const TimedPath path = s_curve(0.8);
  const TrackingResult r = track(path, path.points.front().pose, 30.0);
  EXPECT_LT(r.max_cross_track, 0.1);
  EXPECT_EQ(r.status, PathFollower::Status::kReached);
  EXPECT_NEAR(r.final_pose.x, 8.0, 0.1);
  EXPECT_NEAR(r.final_pose.y, 8.0, 0.1);
  EXPECT_EQ(r.collisions, 0);
}

TEST(PathFollower, SlowsDownInTightCurves) {
  PursuitConfig config;
  PathFollower follower(config);
  TimedPath path;
  test::append_segment(path, {0, 0}, {1, 0}, 1.0);
  test::append_segment(path, {1, 0}, {1, 1}, 1.0);  // a right-angle corner just ahead
  follower.set_path(path);
  VelocityCommand c;
  for (int i = 0; i < 60; ++i) c = follower.update({0.5, 0.0, 0.0}, 1.0, 1.0 / 60, 10.0);
  // The lookahead point round the corner gives kappa > 1 / 0.9 m: the speed is regulated down.
  EXPECT_LT(c.speed, 0.9);
  EXPECT_GT(c.speed, 0.0);
}

TEST(PathFollower, ReversesAlongABackwardsRun) {
  TimedPath path;
  path.robot_id = "r1";
  for (int i = 0; i <= 30; ++i) {  // backwards along -x, facing +x
    path.points.push_back({{6.0 - 0.1 * i, 5.0, 0.0}, 0.2 * i, -0.5});
  }
  const TrackingResult r = track(path, {6.0, 5.0, 0.0}, 15.0);
  EXPECT_EQ(r.status, PathFollower::Status::kReached);
  EXPECT_NEAR(r.final_pose.x, 3.0, 0.1);
  EXPECT_NEAR(r.final_pose.yaw, 0.0, 0.05);
  EXPECT_LT(r.max_cross_track, 0.05);
}

TEST(PathFollower, StopHaltsWithinTheBrakingDistance) {
  World world = test::make_world(test::empty_room(30.0, 10.0));
  const RobotId id = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
  PursuitConfig config;
  config.max_decel = 0.8;  // m/s^2; the robot's own limit (1.0) is not the binding one
  PathFollower follower(config);
  follower.set_path(test::straight_path({1.0, 5.0}, {28.0, 5.0}, 1.0));
  const double dt = world.config().time_step_s;
  const auto drive = [&] {
    const RobotState s = world.robot(id).value();
    const VelocityCommand c = follower.update(s.pose, s.speed, dt, 10.0);
    EXPECT_TRUE(world.set_velocity(id, c.speed, c.turn_rate).ok());
    world.step();
  };
  for (int i = 0; i < 5 * 60; ++i) drive();
  const RobotState at_stop = world.robot(id).value();
  ASSERT_NEAR(at_stop.speed, 1.0, 0.02);
  follower.stop();
  int steps = 0;
  while (follower.status() != PathFollower::Status::kStopped && steps < 600) {
    drive();
    ++steps;
  }
  world.step_for(0.5);  // settle
  const RobotState halted = world.robot(id).value();
  const double travelled = halted.pose.x - at_stop.pose.x;
  const double limit = braking_distance(at_stop.speed, config.max_decel);  // 0.625 m
  // Tolerance: one step of travel at the initial speed (the command reaches the wheels a step
  // late).
  EXPECT_LE(travelled, limit + at_stop.speed * dt);
  EXPECT_GE(travelled, 0.9 * limit);
  EXPECT_LT(std::abs(halted.speed), 1e-3);
  EXPECT_EQ(follower.status(), PathFollower::Status::kStopped);
}

TEST(PathFollower, ReachesTheGoalAndStopsThere) {
  const TrackingResult r =
      track(test::straight_path({1.0, 5.0}, {6.0, 5.0}, 1.0), {1.0, 5.0, 0.0}, 20.0);
  EXPECT_EQ(r.status, PathFollower::Status::kReached);
  EXPECT_NEAR(r.final_pose.x, 6.0, 0.06);
}

TEST(PathFollower, AnEmptyPathLeavesItIdle) {
  PathFollower follower;
  follower.set_path({});
  EXPECT_EQ(follower.status(), PathFollower::Status::kIdle);
  const VelocityCommand c = follower.update({0, 0, 0}, 0.0, 1.0 / 60, 10.0);
  EXPECT_DOUBLE_EQ(c.speed, 0.0);
  EXPECT_DOUBLE_EQ(c.turn_rate, 0.0);
}

}  // namespace
}  // namespace digfleet::sim2d
