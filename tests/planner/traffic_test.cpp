#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "digfleet/planner/fleet_plan.hpp"
#include "digfleet/planner/sample_maps.hpp"
#include "digfleet/planner/timing.hpp"
#include "digfleet/planner/traffic.hpp"

namespace digfleet::planner {
namespace {

ScheduledPath line(const std::string& id, Vec2 a, Vec2 b, double start_time = 0.0) {
  ScheduledPath p;
  p.path = time_path(
      {{a.x, a.y, std::atan2(b.y - a.y, b.x - a.x)}, {b.x, b.y, std::atan2(b.y - a.y, b.x - a.x)}});
  p.path.robot_id = id;
  p.start_time_s = start_time;
  return p;
}

// An independent check: every pair keeps its footprints apart (centre distance >= 2 r) at every
// 10 ms of the whole schedule.
void expect_no_space_time_conflict(const std::vector<ScheduledPath>& paths) {
  double end = 0.0;
  for (const ScheduledPath& p : paths) end = std::max(end, p.start_time_s + p.path.duration_s());
  for (double t = 0.0; t <= end + 0.01; t += 0.01) {
    for (size_t i = 0; i < paths.size(); ++i) {
      for (size_t j = i + 1; j < paths.size(); ++j) {
        const Pose2D a = pose_at(paths[i].path, t - paths[i].start_time_s);
        const Pose2D b = pose_at(paths[j].path, t - paths[j].start_time_s);
        ASSERT_GE(std::hypot(a.x - b.x, a.y - b.y),
                  paths[i].footprint_radius + paths[j].footprint_radius)
            << paths[i].path.robot_id << " and " << paths[j].path.robot_id << " at t = " << t;
      }
    }
  }
}

TEST(FindConflict, CrossingAtTheSameTimeConflictsAndDelayedDoesNot) {
  const ScheduledPath a = line("a", {0.0, 5.0}, {10.0, 5.0});
  const ScheduledPath b = line("b", {5.0, 0.0}, {5.0, 10.0});
  const auto c = find_conflict(a, b);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->robot_a, "a");
  EXPECT_EQ(c->robot_b, "b");
  EXPECT_LT(c->distance, 0.3 + 0.3 + 0.1 + 0.05 + 1e-9);  // radii + margin + half-step pad
  const ScheduledPath later = line("b", {5.0, 0.0}, {5.0, 10.0}, 9.0);
  EXPECT_FALSE(find_conflict(a, later).has_value());
}

TEST(FindConflict, ParkedRobotOnThePathConflictsAfterItsPathEnds) {
  const ScheduledPath a = line("a", {0.0, 5.0}, {10.0, 5.0});
  const ScheduledPath parked = line("b", {4.0, 0.0}, {5.0, 5.0});  // parks on a's line
  EXPECT_TRUE(find_conflict(a, parked).has_value());
}

TEST(DelayStart, ShiftsEveryTimeAndAddsOneWaitPoint) {
  const ScheduledPath a = line("a", {0.0, 0.0}, {2.0, 0.0});
  const TimedPath d = delay_start(a.path, 3.0);
  ASSERT_EQ(d.points.size(), a.path.points.size() + 1);
  EXPECT_NEAR(d.points[0].time_s, 0.0, 1e-12);
  EXPECT_NEAR(d.points[1].time_s, 3.0, 1e-12);
  EXPECT_NEAR(d.duration_s(), a.path.duration_s() + 3.0, 1e-12);
}

TEST(TrafficSchedule, NewcomerWaitsForTheHeldPathAndSaysForWhom) {
  TrafficSchedule schedule;
  ASSERT_TRUE(schedule.negotiate(line("a", {0.0, 5.0}, {10.0, 5.0})).ok());
  // b would cross a's line at x = 5 at t = 6 s, just when a passes there.
  const auto n = schedule.negotiate(line("b", {5.0, 2.0}, {5.0, 8.0}, 2.0));
  ASSERT_TRUE(n.ok()) << n.error().message;
  ASSERT_TRUE(n->wait.has_value());
  EXPECT_EQ(n->wait->robot_id, "b");
  EXPECT_EQ(n->wait->waits_for, std::vector<std::string>{"a"});
  EXPECT_GT(n->wait->duration_s, 0.0);
  EXPECT_EQ(schedule.entries().size(), 2u);
  expect_no_space_time_conflict(schedule.entries());
}

TEST(TrafficSchedule, PathThroughParkedRobotIsUnresolvedWithReason) {
  ScheduleConfig c;
  c.max_wait_s = 5.0;
  TrafficSchedule schedule(c);
  ASSERT_TRUE(schedule.negotiate(line("a", {4.0, 0.0}, {5.0, 5.0})).ok());
  const auto n = schedule.negotiate(line("b", {0.0, 5.0}, {10.0, 5.0}));
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error().message.rfind("conflict unresolved: robot 'b' meets robot 'a'", 0), 0u)
      << n.error().message;
}

std::shared_ptr<const MapGeometry> geometry(const MapDescription& m) {
  auto g = MapGeometry::build(m);
  EXPECT_TRUE(g.ok());
  return std::make_shared<const MapGeometry>(std::move(g).value());
}

TEST(PlanFleet, TwoRobotsHeadOnInCorridorGetConflictFreeSchedule) {
  // A 1 m corridor holds one 0.6 m robot at a time: the second robot must wait for the first.
  const std::vector<RobotTask> tasks{{"a", {2.0, 3.0, 0.0}, {18.0, 4.5, 0.0}},
                                     {"b", {18.0, 1.5, 3.14}, {2.0, 1.5, 3.14}}};
  const auto plan = plan_fleet(geometry(corridor_map(1.0, 8.0)), tasks);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_EQ(plan->paths.size(), 2u);
  expect_no_space_time_conflict(plan->paths);
  ASSERT_EQ(plan->waits.size(), 1u);
  EXPECT_EQ(plan->waits[0].robot_id, "b");
  EXPECT_EQ(plan->waits[0].waits_for, std::vector<std::string>{"a"});
  for (size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_NEAR(plan->paths[i].path.points.back().pose.x, tasks[i].goal.x, 1e-9);
    EXPECT_NEAR(plan->paths[i].path.points.back().pose.y, tasks[i].goal.y, 1e-9);
  }
}

TEST(PlanFleet, FourRobotsThroughOneDoorwayGetConflictFreeSchedule) {
  std::vector<RobotTask> tasks;
  for (int i = 0; i < 4; ++i) {
    std::string id = "r";  // (not "r" + to_string: GCC 12's -Wrestrict false positive)
    id += std::to_string(i);
    tasks.push_back({id, {3.0, 2.0 + 2.0 * i, 0.0}, {17.0, 8.0 - 2.0 * i, 0.0}});
  }
  const auto plan = plan_fleet(geometry(doorway_map(1.0)), tasks);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_EQ(plan->paths.size(), 4u);
  expect_no_space_time_conflict(plan->paths);
  EXPECT_GE(plan->waits.size(), 1u);  // one door: somebody yields
  for (const Wait& w : plan->waits) EXPECT_FALSE(w.waits_for.empty());
}

TEST(PlanFleet, UnreachableRobotIsNamedInTheError) {
  const auto plan =
      plan_fleet(geometry(closed_room_map()), {{"x", {5.0, 5.0, 0.0}, {15.0, 5.0, 0.0}}});
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().message.rfind("robot 'x': goal unreachable", 0), 0u)
      << plan.error().message;
}

}  // namespace
}  // namespace digfleet::planner
