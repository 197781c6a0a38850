#include <gtest/gtest.h>

#include <cmath>

#include "digfleet/core/rng.hpp"
#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"
#include "test_util.hpp"

namespace digfleet::sim2d {
namespace {

using test::empty_room;
using test::make_world;

// Unwrapped heading change accumulated step by step (rad).
struct TurnMeter {
  double last = 0.0;
  double total = 0.0;
  void update(double yaw) {
    total += std::remainder(yaw - last, 2.0 * M_PI);
    last = yaw;
  }
};

TEST(World, ConstantWheelSpeedsCoverTheKinematicDistanceAndTurnWithin2Percent) {
  World world = make_world(empty_room(40.0, 40.0));
  const RobotConfig config;
  const RobotId id = world.add_robot("r1", {20.0, 14.0, 0.0}, config).value();
  const double left = 0.4, right = 0.6;  // m/s
  ASSERT_TRUE(world.set_wheel_speeds(id, left, right).ok());
  const double v = 0.5 * (left + right);                // 0.5 m/s
  const double w = (right - left) / config.wheel_base;  // 0.444 rad/s
  const double duration = 10.0;
  TurnMeter turn;
  for (int i = 0; i < 600; ++i) {
    world.step();
    turn.update(world.robot(id)->pose.yaw);
  }
  // Kinematics with the acceleration ramps: v T - v^2 / (2 a), w T - w^2 / (2 alpha).
  const double distance = v * duration - v * v / (2.0 * config.max_accel);
  const double angle = w * duration - w * w / (2.0 * config.max_angular_accel);
  const RobotState state = world.robot(id).value();
  EXPECT_NEAR(state.odometer, distance, 0.02 * distance);
  EXPECT_NEAR(turn.total, angle, 0.02 * angle);
  EXPECT_NEAR(state.speed, v, 0.02 * v);
  EXPECT_NEAR(state.turn_rate, w, 0.02 * w);
  EXPECT_LT(std::abs(state.lateral_speed), 0.01);  // m/s: the lateral impulse stops sliding
  EXPECT_EQ(state.collisions, 0);
}

TEST(World, EqualWheelSpeedsDriveStraightAlongTheHeading) {
  World world = make_world(empty_room());
  const RobotId id = world.add_robot("r1", {2.0, 5.0, 0.3}, {}).value();
  ASSERT_TRUE(world.set_wheel_speeds(id, 0.8, 0.8).ok());
  world.step_for(5.0);
  const RobotState s = world.robot(id).value();
  const double travelled = 0.8 * 5.0 - 0.8 * 0.8 / 2.0;  // m, with the 1 m/s^2 ramp
  EXPECT_NEAR(s.pose.x, 2.0 + travelled * std::cos(0.3), 0.02 * travelled);
  EXPECT_NEAR(s.pose.y, 5.0 + travelled * std::sin(0.3), 0.02 * travelled);
  EXPECT_NEAR(s.pose.yaw, 0.3, 1e-3);
}

TEST(World, WheelCommandsAreLimitedBySpeedAndTurnRate) {
  World world = make_world(empty_room(40.0, 40.0));
  RobotConfig config;
  const RobotId id = world.add_robot("r1", {20.0, 20.0, 0.0}, config).value();
  ASSERT_TRUE(world.set_wheel_speeds(id, 5.0, 5.0).ok());
  world.step_for(3.0);
  EXPECT_NEAR(world.robot(id)->speed, config.max_speed, 1e-3);
  ASSERT_TRUE(world.set_wheel_speeds(id, -3.0, 3.0).ok());
  world.step_for(3.0);
  EXPECT_NEAR(world.robot(id)->turn_rate, config.max_turn_rate, 1e-3);
}

TEST(World, RobotDrivenIntoAWallRecordsTheCollisionAndStaysOutOfIt) {
  MapDescription map = empty_room();
  map.walls.push_back({"east", {5.0, 0.0}, {5.0, 10.0}, 0.2});
  World world = make_world(map);
  const RobotConfig config;  // radius 0.3 m
  const RobotId id = world.add_robot("r1", {2.0, 5.0, 0.0}, config).value();
  ASSERT_TRUE(world.set_wheel_speeds(id, 1.0, 1.0).ok());
  world.step_for(8.0);  // would be 7 m in free space
  const RobotState s = world.robot(id).value();
  // The wall's face is at x = 4.9; the robot's surface stays out of it (Box2D's skin 0.01 m
  // plus linear slop 0.005 m of tolerance).
  EXPECT_LE(s.pose.x + config.radius, 4.9 + 0.015);
  EXPECT_GE(s.pose.x + config.radius, 4.9 - 0.03);
  EXPECT_NEAR(s.pose.y, 5.0, 0.01);
  EXPECT_GE(s.collisions, 1);
  ASSERT_FALSE(world.collisions().empty());
  const CollisionEvent& first = world.collisions().front();
  EXPECT_EQ(first.other, "wall 'east'");
  EXPECT_EQ(first.other_kind, CollisionEvent::Other::kStatic);
  EXPECT_TRUE(first.robot == id);
  EXPECT_NEAR(first.point.x, 4.9, 0.05);
  EXPECT_NEAR(first.time_s, (4.9 - 0.3 - 2.0 + 0.5) / 1.0, 0.1);  // ramp: 0.5 m lost
}

TEST(World, RobotsCollidingWithEachOtherBothRecordIt) {
  World world = make_world(empty_room());
  const RobotId a = world.add_robot("a", {4.0, 5.0, 0.0}, {}).value();
  const RobotId b = world.add_robot("b", {8.0, 5.0, M_PI}, {}).value();
  ASSERT_TRUE(world.set_wheel_speeds(a, 0.8, 0.8).ok());
  ASSERT_TRUE(world.set_wheel_speeds(b, 0.8, 0.8).ok());
  world.step_for(4.0);
  EXPECT_GE(world.robot(a)->collisions, 1);
  EXPECT_GE(world.robot(b)->collisions, 1);
  EXPECT_EQ(world.collisions().front().other_kind, CollisionEvent::Other::kRobot);
  EXPECT_GE(world.robot(b)->pose.x - world.robot(a)->pose.x, 0.6 - 0.03);
}

TEST(World, RobotPlacedInsideAnObstacleIsRejected) {
  MapDescription map = empty_room();
  map.circles.push_back({"bin", {5.0, 5.0}, 0.5});
  World world = make_world(map);
  const Result<RobotId> id = world.add_robot("r1", {5.2, 5.0, 0.0}, {});
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.error().message,
            "robot 'r1' at (5.2, 5) is inside circle 'bin' (clearance -0.3 m, footprint radius "
            "0.3 m)");
  ASSERT_TRUE(world.add_robot("r1", {2.0, 2.0, 0.0}, {}).ok());
  EXPECT_EQ(world.add_robot("r2", {2.3, 2.0, 0.0}, {}).error().message,
            "robot 'r2' overlaps robot 'r1'");
}

TEST(World, StaleHandlesFromAnotherWorldAreRejected) {
  World a = make_world(empty_room());
  World b = make_world(empty_room());
  const RobotId id = a.add_robot("r1", {2.0, 2.0, 0.0}, {}).value();
  ASSERT_TRUE(b.add_robot("r1", {2.0, 2.0, 0.0}, {}).ok());
  EXPECT_FALSE(b.robot(id).ok());
  EXPECT_FALSE(b.set_wheel_speeds(id, 1.0, 1.0).ok());
}

TEST(World, PersonWalksTheRouteAtItsSpeedPausesAndFacesTheWaypointYaw) {
  World world = make_world(empty_room());
  PersonSpec spec;
  spec.name = "ann";
  spec.start = {2.0, 2.0, 0.0};
  spec.route = {{{6.0, 2.0}, 1.0, 1.0, std::nullopt}, {{6.0, 5.0}, 0.5, 0.0, M_PI}};
  spec.gestures = {{1.0, synth::Gesture::kBeckoning}, {6.0, synth::Gesture::kStop}};
  const PersonId id = world.add_person(spec).value();
  world.step_for(2.0);
  EXPECT_NEAR(world.person(id)->pose.x, 4.0, 0.02);  // 1 m/s for 2 s
  EXPECT_NEAR(world.person(id)->pose.yaw, 0.0, 1e-9);
  EXPECT_EQ(world.person(id)->gesture, synth::Gesture::kBeckoning);
  world.step_for(2.5);  // arrives at 4 s, waits 1 s
  EXPECT_NEAR(world.person(id)->pose.x, 6.0, 1e-3);
  EXPECT_NEAR(world.person(id)->pose.y, 2.0, 1e-3);
  world.step_for(8.0);  // 3 m at 0.5 m/s after the pause
  const PersonState s = world.person(id).value();
  EXPECT_NEAR(s.pose.y, 5.0, 1e-3);
  EXPECT_NEAR(s.pose.yaw, M_PI, 1e-9);
  EXPECT_TRUE(s.route_done);
  EXPECT_EQ(s.gesture, synth::Gesture::kStop);
  EXPECT_DOUBLE_EQ(s.gesture_start_s, 6.0);
  ASSERT_TRUE(world.set_gesture(id, synth::Gesture::kThumbsUp).ok());
  EXPECT_EQ(world.person(id)->gesture, synth::Gesture::kThumbsUp);
}

TEST(World, StepForTakesWholeFixedSteps) {
  World world = make_world(empty_room());
  world.step_for(1.0);
  EXPECT_EQ(world.step_count(), 60);
  EXPECT_NEAR(world.time_s(), 1.0, 1e-12);
}

// A scenario: robots with random goals drawn from the seed, driven by the controller, and a
// walking person; the hash of the final state is the golden check.
std::uint64_t run_scenario(std::uint64_t seed) {
  MapDescription map = empty_room(20.0, 12.0);
  map.walls.push_back({"divider", {10.0, 0.0}, {10.0, 7.0}, 0.2});
  map.circles.push_back({"pillar", {5.0, 6.0}, 0.4});
  World world = make_world(map);
  Rng rng(seed);
  std::vector<RobotId> ids;
  std::vector<PathFollower> followers;
  for (int i = 0; i < 3; ++i) {
    const Vec2 start{1.5 + 2.5 * i, 1.5};
    const RobotId id =
        world.add_robot("r" + std::to_string(i), {start.x, start.y, M_PI / 2}, {}).value();
    const Vec2 goal{rng.uniform(1.0, 9.0), rng.uniform(8.0, 11.0)};
    TimedPath path;
    test::append_segment(path, start, {start.x, 4.0}, 0.8);
    test::append_segment(path, {start.x, 4.0}, goal, 0.8);
    PathFollower follower;
    follower.set_path(path);
    ids.push_back(id);
    followers.push_back(std::move(follower));
  }
  PersonSpec person;
  person.name = "ann";
  person.start = {15.0, 2.0, 0.0};
  person.route = {{{15.0, 10.0}, rng.uniform(0.8, 1.4), 0.5, std::nullopt},
                  {{18.0, 2.0}, 1.0, 0.0, std::nullopt}};
  person.loop = true;
  EXPECT_TRUE(world.add_person(person).ok());
  for (int step = 0; step < 60 * 20; ++step) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const RobotState s = world.robot(ids[i]).value();
      const VelocityCommand c =
          followers[i].update(s.pose, s.speed, world.config().time_step_s,
                              world.obstacle_distance({s.pose.x, s.pose.y}, 5.0));
      EXPECT_TRUE(world.set_velocity(ids[i], c.speed, c.turn_rate).ok());
    }
    world.step();
  }
  return world.hash();
}

TEST(World, SameScenarioAndSeedGiveTheGoldenFinalHash) {
  const std::uint64_t first = run_scenario(7);
  EXPECT_EQ(first, run_scenario(7));
  EXPECT_NE(first, run_scenario(8));
  // Golden value for Debian 12's Box2D 2.4.1 on x86-64 (float physics: another Box2D build or
  // architecture may legitimately differ; update it deliberately when the physics changes).
  EXPECT_EQ(first, 448344436431579641ull) << "hash " << first;
}

}  // namespace
}  // namespace digfleet::sim2d
