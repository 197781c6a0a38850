#include "digfleet/scenarios/moving_camera.hpp"

#include <gtest/gtest.h>

#include <numeric>

namespace digfleet::scenarios {
namespace {

constexpr int kStop = 11;
constexpr int kThumbsDown = 10;
constexpr int kBeckoning = 6;
constexpr std::size_t kNull = interpreter::kNullGesture;

GestureProbabilities window_of(std::initializer_list<std::pair<int, double>> entries) {
  GestureProbabilities p{};
  for (const auto& [c, v] : entries) p[static_cast<std::size_t>(c)] = v;
  return p;
}

TEST(CameraMoving, IsSpeedOrTurnRateAboveItsThresholdEitherWay) {
  const MovingCameraSettings s;  // 0.05 m/s, 0.1 rad/s
  EXPECT_FALSE(camera_moving(0.0, 0.0, s));
  EXPECT_FALSE(camera_moving(0.05, -0.1, s));
  EXPECT_TRUE(camera_moving(0.06, 0.0, s));
  EXPECT_TRUE(camera_moving(-0.3, 0.0, s));  // reversing
  EXPECT_TRUE(camera_moving(0.0, -0.2, s));  // turning in place
}

TEST(MotionHistory, CountsTheMovingShareOfItsLastWindowFramesOnly) {
  MotionHistory h(4);
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 0.0);
  h.push(true);
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 1.0);
  h.push(false);
  h.push(false);
  h.push(true);
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 0.5);
  h.push(false);  // the first frame (moving) leaves the window
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 0.25);
  for (int i = 0; i < 4; ++i) h.push(false);
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 0.0);
  h.push(true);
  h.clear();
  EXPECT_DOUBLE_EQ(h.moving_fraction(), 0.0);
}

TEST(GateMovingWindow, LeavesAWindowOfAStillCameraAlone) {
  const GestureProbabilities p = window_of({{kBeckoning, 0.7}, {static_cast<int>(kNull), 0.3}});
  const MovingCameraSettings s;  // at most 0.1 of the frames moving
  EXPECT_FALSE(gate_moving_window(p, 0.0, {kStop, kThumbsDown}, s).has_value());
  EXPECT_FALSE(gate_moving_window(p, 0.1, {kStop, kThumbsDown}, s).has_value());
  EXPECT_TRUE(gate_moving_window(p, 0.11, {kStop, kThumbsDown}, s).has_value());
}

TEST(GateMovingWindow, AMovingCameraKeepsOnlyTheHaltingGesturesAndGivesTheRestToNull) {
  const GestureProbabilities p = window_of({{kBeckoning, 0.4},
                                            {kStop, 0.3},
                                            {kThumbsDown, 0.1},
                                            {0, 0.05},
                                            {static_cast<int>(kNull), 0.15}});
  const GestureProbabilities g = gate_moving_window(p, 0.5, {kStop, kThumbsDown}, {}).value();
  EXPECT_DOUBLE_EQ(g[kStop], 0.3);
  EXPECT_DOUBLE_EQ(g[kThumbsDown], 0.1);
  EXPECT_DOUBLE_EQ(g[kBeckoning], 0.0);
  EXPECT_DOUBLE_EQ(g[0], 0.0);
  EXPECT_DOUBLE_EQ(g[kNull], 0.15 + 0.4 + 0.05);
  EXPECT_DOUBLE_EQ(std::accumulate(g.begin(), g.end(), 0.0),
                   std::accumulate(p.begin(), p.end(), 0.0));
}

TEST(GateMovingWindow, AFractionOfOneOrMoreTurnsTheGateOff) {
  MovingCameraSettings off;
  off.max_moving_fraction = 1.0;
  const GestureProbabilities p = window_of({{kBeckoning, 1.0}});
  EXPECT_FALSE(gate_moving_window(p, 1.0, {kStop}, off).has_value());
}

}  // namespace
}  // namespace digfleet::scenarios
