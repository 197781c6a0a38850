#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "digfleet/planner/goals.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/planner/sample_maps.hpp"

namespace digfleet::planner {
namespace {

std::shared_ptr<const MapGeometry> geometry(const MapDescription& m) {
  auto g = MapGeometry::build(m);
  EXPECT_TRUE(g.ok());
  return std::make_shared<const MapGeometry>(std::move(g).value());
}

PathPlanner make(std::shared_ptr<const MapGeometry> map, PlannerConfig c) {
  auto p = PathPlanner::create(std::move(map), c);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
  return std::move(p).value();
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

// Collision-free at the footprint: every pose, and every point between consecutive poses at
// 1 cm, keeps the clearance (1 mm tolerance for the tracer's minimum step).
void expect_collision_free(const MapGeometry& map, const std::vector<Pose2D>& poses, double r) {
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Pose2D& a = poses[i];
    const Pose2D& b = poses[i + 1];
    const int n = std::max(1, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / 0.01));
    for (int k = 0; k <= n; ++k) {
      const double u = static_cast<double>(k) / n;
      const Vec2 p{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)};
      ASSERT_GE(map.clearance(p), r - 1e-3) << "between poses " << i << " and " << i + 1;
    }
  }
}

void expect_pose_near(const Pose2D& a, const Pose2D& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(wrap_angle(a.yaw - b.yaw), 0.0, tol);
}

void expect_speed_limits(const TimedPath& p, const TimingConfig& c) {
  for (size_t i = 1; i < p.points.size(); ++i) {
    const double dt = p.points[i].time_s - p.points[i - 1].time_s;
    ASSERT_GE(dt, 0.0);
    EXPECT_LE(std::abs(p.points[i].speed), c.max_speed + 1e-9);
    if (dt > 0.0) {
      const double ds = std::hypot(p.points[i].pose.x - p.points[i - 1].pose.x,
                                   p.points[i].pose.y - p.points[i - 1].pose.y);
      EXPECT_LE(ds / dt, c.max_speed + 1e-6);
    }
  }
}

// The contract every planner choice passes (OMPL's PlannerTest::testSolveAndClear in spirit).
class PlannerContract : public ::testing::TestWithParam<std::string> {
 protected:
  PlannerConfig config() const {
    PlannerConfig c;
    c.planner = GetParam();
    c.time_budget_s = 2.0;  // a ceiling: solutions come in milliseconds
    c.timing.max_speed = 0.8;
    return c;
  }
};

TEST_P(PlannerContract, PathThroughDoorIsCollisionFreeTimedAndEndsAtGoal) {
  const auto map = geometry(rooms_map());
  const PathPlanner planner = make(map, config());
  const Pose2D start{2.0, 2.0, 0.0};
  const Pose2D goal{17.0, 17.0, 1.0};  // the opposite room: two doors away
  const auto path = planner.plan(start, goal);
  ASSERT_TRUE(path.ok()) << path.error().message;
  expect_pose_near(path->poses.front(), start, 1e-9);
  expect_pose_near(path->poses.back(), goal, 1e-9);
  expect_pose_near(path->timed.points.back().pose, goal, 1e-9);
  expect_collision_free(*map, path->poses, 0.3);
  expect_speed_limits(path->timed, planner.config().timing);
  EXPECT_NEAR(path->timed.points.front().time_s, 0.0, 1e-12);
  EXPECT_GE(path->length_m, std::hypot(15.0, 15.0));     // no shorter than the straight line
  EXPECT_LE(path->length_m, path->raw_length_m + 1e-9);  // simplification never lengthens
  EXPECT_EQ(path->planner, GetParam());
}

TEST_P(PlannerContract, WarehouseAcrossAislesIsCollisionFree) {
  const auto map = geometry(warehouse_map(30.0, 3));
  const PathPlanner planner = make(map, config());
  const auto path = planner.plan({1.0, 1.0, 0.0}, {28.5, 28.5, 0.0});
  ASSERT_TRUE(path.ok()) << path.error().message;
  expect_collision_free(*map, path->poses, 0.3);
  expect_speed_limits(path->timed, planner.config().timing);
}

TEST_P(PlannerContract, ClosedOffRoomIsUnreachable) {
  const PathPlanner planner = make(geometry(closed_room_map()), config());
  const auto path = planner.plan({5.0, 5.0, 0.0}, {15.0, 5.0, 0.0});
  ASSERT_FALSE(path.ok());
  EXPECT_TRUE(starts_with(path.error().message, "goal unreachable")) << path.error().message;
}

TEST_P(PlannerContract, StartInWallIsRefused) {
  const PathPlanner planner = make(geometry(doorway_map()), config());
  const auto path = planner.plan({10.0, 2.0, 0.0}, {15.0, 5.0, 0.0});
  ASSERT_FALSE(path.ok());
  EXPECT_TRUE(starts_with(path.error().message, "start in collision")) << path.error().message;
}

INSTANTIATE_TEST_SUITE_P(EveryPlanner, PlannerContract, ::testing::ValuesIn(planner_names()),
                         [](const auto& info) { return info.param; });

TEST(PathPlanner, UnknownPlannerAndParameterAreRejectedWhenCreated) {
  const auto map = geometry(doorway_map());
  PlannerConfig c;
  c.planner = "astar";
  const auto bad = PathPlanner::create(map, c);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "unknown planner 'astar' (expected rrtconnect, rrtstar, prmstar, bitstar or kpiece1)");
  c.planner = "RRTConnect";
  c.params = {{"speed", "3"}};
  const auto param = PathPlanner::create(map, c);
  ASSERT_FALSE(param.ok());
  EXPECT_EQ(param.error().message, "unknown parameter 'speed' for planner 'rrtconnect'");
  c.params = {{"range", "1.5"}};
  EXPECT_TRUE(PathPlanner::create(map, c).ok());
}

TEST(PathPlanner, GoalOccupiedByAnotherRobotIsInCollision) {
  const PathPlanner planner = make(geometry(doorway_map()), {});
  const auto path = planner.plan({2.0, 5.0, 0.0}, {15.0, 5.0, 0.0}, {{{15.2, 5.0}, 0.3}});
  ASSERT_FALSE(path.ok());
  EXPECT_TRUE(starts_with(path.error().message, "goal in collision")) << path.error().message;
}

TEST(PathPlanner, TinyBudgetOnHardQueryReportsBudgetExhausted) {
  PlannerConfig c;
  c.planner = "kpiece1";
  c.time_budget_s = 1e-6;
  const PathPlanner planner = make(geometry(warehouse_map(30.0, 2)), c);
  const auto path = planner.plan({1.0, 1.0, 0.0}, {28.5, 28.5, 0.0});
  ASSERT_FALSE(path.ok());
  EXPECT_TRUE(starts_with(path.error().message, "time budget exhausted")) << path.error().message;
}

TEST(PathPlanner, ReedsSheppPathIsCollisionFreeAndEndsAtGoalPose) {
  PlannerConfig c;
  c.space = StateSpaceKind::kReedsShepp;
  c.turning_radius = 0.5;
  c.time_budget_s = 2.0;
  const auto map = geometry(doorway_map(1.2));
  const PathPlanner planner = make(map, c);
  const Pose2D goal{15.0, 7.0, 3.0};
  const auto path = planner.plan({3.0, 3.0, 0.0}, goal);
  ASSERT_TRUE(path.ok()) << path.error().message;
  expect_pose_near(path->poses.back(), goal, 1e-9);
  // Reeds-Shepp motions are curves: check every dense pose (spacing 0.1 m) at the clearance.
  for (const Pose2D& p : path->poses) EXPECT_GE(map->clearance({p.x, p.y}), 0.3 - 1e-3);
  expect_speed_limits(path->timed, c.timing);
}

TEST(PathPlanner, FreeStraightLineNeedsNoSearch) {
  const PathPlanner planner = make(geometry(open_hall_map()), {});
  const auto path = planner.plan({1.0, 1.0, 0.0}, {5.0, 4.0, 0.0});
  ASSERT_TRUE(path.ok());
  EXPECT_NEAR(path->length_m, 5.0, 1e-9);
}

}  // namespace
}  // namespace digfleet::planner
