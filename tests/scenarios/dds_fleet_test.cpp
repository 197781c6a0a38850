// The DDS fleet driver on its own: a sim2d World with robots, commands through the coordinator,
// the agents driving the world's robots, the addressed robots read from the coordinator's events.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "digfleet/planner/sample_maps.hpp"
#include "digfleet/scenarios/fleet_driver.hpp"

namespace digfleet::scenarios {
namespace {

// The tests' fleets: loopback, no multicast, no peers, a partition unique to each fleet.
constexpr std::uint32_t kDomain = 37;

// "go there": the user stands at `from` and points at `to` (go_to cuts the ray at max_range).
FleetRequest go_to(const Vec2& from, const Vec2& to, interpreter::Target target) {
  interpreter::Command c;
  c.action = "go_to";
  c.target = target;
  c.confidence = 0.9;
  c.parameters.push_back({"max_range", {true, std::hypot(to.x - from.x, to.y - from.y), "m", ""}});
  return {c, "user", {from.x, from.y, 0.0}, std::atan2(to.y - from.y, to.x - from.x)};
}

FleetRequest stop(interpreter::Target target) {
  FleetRequest r;
  r.command.action = "stop";
  r.command.target = target;
  r.command.confidence = 1.0;
  r.user = "user";
  r.user_pose = {15, 15, 0};
  return r;
}

class DdsFleetDriver : public ::testing::Test {
 protected:
  void SetUp() override {
    world.emplace(std::move(sim2d::World::create(planner::open_hall_map()).value()));
    ASSERT_TRUE(world->add_robot("r1", {3, 3, 0}).ok());
    ASSERT_TRUE(world->add_robot("r2", {3, 8, 0}).ok());
    DdsFleetConfig config;
    config.domain = kDomain;
    Result<std::unique_ptr<FleetDriver>> made = make_dds_fleet(*world, config);
    ASSERT_TRUE(made.ok()) << made.error().message;
    driver = std::move(made.value());
  }
  // Steps the driver and the world until the fleet is idle or `seconds` passed.
  void run(double seconds) {
    const double end = world->time_s() + seconds;
    while (world->time_s() < end) {
      driver->update(world->time_s(), world->config().time_step_s);
      world->step();
      if (!driver->busy()) break;
    }
  }
  RobotSnapshot robot(const std::string& name) const {
    for (const RobotSnapshot& r : driver->robots()) {
      if (r.name == name) return r;
    }
    ADD_FAILURE() << "no robot " << name;
    return {};
  }
  int count(const std::vector<FleetLogEvent>& events, const std::string& kind) const {
    return static_cast<int>(std::count_if(events.begin(), events.end(),
                                          [&](const FleetLogEvent& e) { return e.kind == kind; }));
  }
  std::optional<sim2d::World> world;
  std::unique_ptr<FleetDriver> driver;
};

TEST_F(DdsFleetDriver, EveryRobotJoinsTheCoordinatorBeforeTheFirstCommand) {
  const std::vector<FleetLogEvent> events = driver->take_events();
  EXPECT_EQ(count(events, "robot-joined"), 2);
  EXPECT_FALSE(driver->busy());
  EXPECT_EQ(robot("r1").status, "idle");
}

TEST_F(DdsFleetDriver, NamedRobotIsAddressedAndDrivesTheWorldRobotToTheGoal) {
  (void)driver->take_events();
  const auto addressed =
      driver->submit(go_to({3, 10}, {8, 10}, {interpreter::TargetKind::kNamed, "r2"}), 0.0);
  EXPECT_EQ(addressed, (std::vector<std::string>{"r2"}));
  EXPECT_TRUE(driver->busy());
  EXPECT_EQ(robot("r2").status, "moving");
  run(30.0);
  const RobotSnapshot r2 = robot("r2");
  EXPECT_EQ(r2.status, "reached");
  EXPECT_NEAR(r2.pose.x, 8.0, 0.4);  // a ray at y = 10 m passes the pillars at 7.5 m
  EXPECT_NEAR(r2.pose.y, 10.0, 0.2);
  // The world's robot moved, not only the agent's idea of it.
  EXPECT_NEAR(world->robot(world->robots()[1])->pose.x, r2.pose.x, 1e-9);
  EXPECT_NEAR(robot("r1").pose.x, 3.0, 1e-6);
  EXPECT_EQ(driver->goals_reached(), 1);
  const std::vector<FleetLogEvent> events = driver->take_events();
  EXPECT_EQ(count(events, "command-accepted"), 1);
  EXPECT_EQ(count(events, "assigned"), 1);
  EXPECT_EQ(count(events, "acknowledged"), 1);
  EXPECT_EQ(count(events, "done"), 1);
}

TEST_F(DdsFleetDriver, NearestRobotWinsAndAnUnknownRobotIsRejected) {
  EXPECT_EQ(driver->submit(go_to({2, 3.5}, {7, 3}, {interpreter::TargetKind::kNearest, {}}), 0.0),
            (std::vector<std::string>{"r1"}));
  (void)driver->take_events();
  EXPECT_TRUE(
      driver->submit(go_to({2, 3}, {7, 3}, {interpreter::TargetKind::kNamed, "r9"}), 0.0).empty());
  const std::vector<FleetLogEvent> events = driver->take_events();
  ASSERT_EQ(count(events, "command-rejected"), 1);
}

TEST_F(DdsFleetDriver, StopAllHaltsEveryMovingRobot) {
  driver->submit(go_to({3, 3}, {20, 3}, {interpreter::TargetKind::kNamed, "r1"}), 0.0);
  driver->submit(go_to({3, 8}, {20, 8}, {interpreter::TargetKind::kNamed, "r2"}), 0.0);
  run(4.0);
  EXPECT_GT(robot("r1").pose.x, 4.0);
  const auto addressed = driver->submit(stop({interpreter::TargetKind::kAll, {}}), world->time_s());
  EXPECT_EQ(addressed, (std::vector<std::string>{"r1", "r2"}));
  run(5.0);
  EXPECT_FALSE(driver->busy());
  for (const RobotSnapshot& r : driver->robots()) {
    EXPECT_EQ(r.status, "stopped") << r.name;
    EXPECT_LT(r.pose.x, 12.0) << r.name;
  }
  EXPECT_EQ(driver->goals_reached(), 0);
}

}  // namespace
}  // namespace digfleet::scenarios
