#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "digfleet/planner/goals.hpp"
#include "digfleet/planner/timing.hpp"

namespace digfleet::planner {
namespace {

constexpr double kTol = 1e-9;

std::vector<Pose2D> straight(double length, double spacing) {
  std::vector<Pose2D> out;
  const int n = static_cast<int>(std::round(length / spacing));
  for (int i = 0; i <= n; ++i) out.push_back({length * i / n, 0.0, 0.0});
  return out;
}

// Checks the limits between consecutive points: speed, acceleration and turn rate.
void expect_within_limits(const TimedPath& p, const TimingConfig& c) {
  for (size_t i = 1; i < p.points.size(); ++i) {
    const PathPoint& a = p.points[i - 1];
    const PathPoint& b = p.points[i];
    const double dt = b.time_s - a.time_s;
    ASSERT_GE(dt, 0.0);
    EXPECT_LE(std::abs(b.speed), c.max_speed + kTol);
    if (dt <= 0.0) continue;
    const double ds = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y);
    EXPECT_LE(ds / dt, c.max_speed + 1e-6) << "segment " << i;
    EXPECT_LE(std::abs(std::abs(b.speed) - std::abs(a.speed)) / dt, c.max_accel + 1e-6) << i;
    EXPECT_LE(std::abs(wrap_angle(b.pose.yaw - a.pose.yaw)) / dt, c.max_angular_speed + 1e-6) << i;
  }
}

TEST(Trapezoid, LongDistanceCruisesAndShortIsTriangular) {
  // 10 m at 1 m/s, 0.5 m/s^2: 2 s up, 2 s down (2 m), 8 m cruise: 12 s.
  EXPECT_NEAR(trapezoid_duration(10.0, 1.0, 0.5), 12.0, kTol);
  // 1 m: triangular, peak sqrt(0.5) m/s, 2 * sqrt(1 / 0.5) s.
  EXPECT_NEAR(trapezoid_duration(1.0, 1.0, 0.5), 2.0 * std::sqrt(2.0), kTol);
  EXPECT_NEAR(trapezoid_duration(0.0, 1.0, 0.5), 0.0, kTol);
}

TEST(TimePath, StraightLineMatchesTrapezoidAndStartsAndEndsAtRest) {
  const TimingConfig c;
  const TimedPath p = time_path(straight(10.0, 0.1), c);
  EXPECT_NEAR(p.duration_s(), 12.0, 1e-6);
  EXPECT_NEAR(p.points.front().speed, 0.0, kTol);
  EXPECT_NEAR(p.points.back().speed, 0.0, kTol);
  EXPECT_NEAR(p.points[50].speed, 1.0, kTol);  // 5 m in: cruising
  expect_within_limits(p, c);
}

TEST(TimePath, TurnInPlaceTakesTrapezoidalYawProfile) {
  const TimingConfig c;
  const TimedPath p = time_path({{1.0, 1.0, 0.0}, {1.0, 1.0, std::numbers::pi}}, c);
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_NEAR(p.duration_s(), trapezoid_duration(std::numbers::pi, 1.5, 3.0), kTol);
  EXPECT_NEAR(p.points.back().speed, 0.0, kTol);
}

TEST(TimePath, ArcIsSlowerThanLateralAccelerationAllows) {
  TimingConfig c;
  c.max_lateral_accel = 0.25;  // on a 1 m radius: v <= 0.5 m/s
  std::vector<Pose2D> arc;
  for (int i = 0; i <= 200; ++i) {
    const double a = std::numbers::pi * i / 200.0;
    arc.push_back({std::sin(a), 1.0 - std::cos(a), a});
  }
  const TimedPath p = time_path(arc, c);
  double peak = 0.0;
  for (const PathPoint& q : p.points) peak = std::max(peak, q.speed);
  EXPECT_NEAR(peak, 0.5, 0.01);  // chord curvature differs from 1/R by < 1e-4
  expect_within_limits(p, c);
}

TEST(TimePath, ReverseMotionHasNegativeSpeed) {
  std::vector<Pose2D> back;
  for (int i = 0; i <= 20; ++i) back.push_back({-0.1 * i, 0.0, 0.0});  // facing +x, moving -x
  const TimedPath p = time_path(back);
  EXPECT_LT(p.points[10].speed, 0.0);
  expect_within_limits(p, TimingConfig{});
}

TEST(PoseAt, InterpolatesAndClampsToTheEnds) {
  TimedPath p;
  p.points = {{{0.0, 0.0, 0.0}, 0.0, 0.0}, {{2.0, 0.0, 0.0}, 2.0, 1.0}};
  EXPECT_NEAR(pose_at(p, 0.5).x, 0.5, kTol);
  EXPECT_NEAR(pose_at(p, -1.0).x, 0.0, kTol);
  EXPECT_NEAR(pose_at(p, 5.0).x, 2.0, kTol);
}

}  // namespace
}  // namespace digfleet::planner
