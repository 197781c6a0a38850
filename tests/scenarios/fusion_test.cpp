#include <gtest/gtest.h>

#include "digfleet/scenarios/fusion.hpp"

namespace digfleet::scenarios {
namespace {

RobotWindow window(const std::string& robot, int label, double p, double distance, double t = 1.0) {
  RobotWindow w;
  w.robot = robot;
  w.time_s = t;
  for (auto& x : w.probabilities) x = (1.0 - p) / 12;
  w.probabilities[static_cast<std::size_t>(label)] = p;
  w.confidence = p;
  w.distance_m = distance;
  return w;
}

TEST(FusionWeight, HalvesAtTheReferenceDistanceAndScalesWithConfidence) {
  const FusionSettings s;  // reference 15 m
  EXPECT_DOUBLE_EQ(fusion_weight(0.8, 0.0, s), 0.8);
  EXPECT_DOUBLE_EQ(fusion_weight(0.8, 15.0, s), 0.4);
  EXPECT_DOUBLE_EQ(fusion_weight(1.0, 30.0, s), 0.2);
  EXPECT_DOUBLE_EQ(fusion_weight(-0.1, 1.0, s), 0.0);
}

TEST(FuseWindows, OneWindowPassesThroughWithItsRobot) {
  const FusedScores f = fuse_windows({window("r1", 6, 0.9, 10)}, 1.0, {});
  EXPECT_EQ(f.contributors, (std::vector<std::string>{"r1"}));
  EXPECT_DOUBLE_EQ(f.weights[0], 1.0);
  EXPECT_DOUBLE_EQ(f.scores.probabilities[6], 0.9);
  EXPECT_DOUBLE_EQ(f.scores.time_s, 1.0);
}

TEST(FuseWindows, TheNearConfidentRobotOutweighsTheFarUnsureOne) {
  // r1 at 5 m says beckoning 0.9 (w = 0.9 / (1 + 1/9) = 0.81); r2 at 30 m says go-back 0.6
  // (w = 0.6 / 5 = 0.12). Normalized: 0.871 and 0.129.
  const FusedScores f = fuse_windows({window("r1", 6, 0.9, 5), window("r2", 0, 0.6, 30)}, 1.0, {});
  ASSERT_EQ(f.contributors.size(), 2u);
  EXPECT_NEAR(f.weights[0], 0.81 / 0.93, 1e-12);
  EXPECT_NEAR(f.scores.probabilities[6], 0.81 / 0.93 * 0.9 + 0.12 / 0.93 * 0.4 / 12, 1e-12);
  EXPECT_GT(f.scores.probabilities[6], f.scores.probabilities[0]);
}

TEST(FuseWindows, StaleWindowsAreLeftOut) {
  const FusedScores f =
      fuse_windows({window("r1", 6, 0.9, 5, 0.5), window("r2", 0, 0.8, 5, 1.0)}, 1.0, {});
  EXPECT_EQ(f.contributors, (std::vector<std::string>{"r2"}));
  EXPECT_DOUBLE_EQ(f.scores.probabilities[0], 0.8);
}

TEST(FuseWindows, NothingFreshGivesNullWithNoContributors) {
  const FusedScores f = fuse_windows({window("r1", 6, 0.9, 5, 0.0)}, 5.0, {});
  EXPECT_TRUE(f.contributors.empty());
  EXPECT_DOUBLE_EQ(f.scores.probabilities[12], 1.0);
  EXPECT_DOUBLE_EQ(f.scores.probabilities[6], 0.0);
}

TEST(FuseWindows, ZeroConfidenceEverywhereAveragesEqually) {
  const FusedScores f = fuse_windows({window("r1", 6, 0.0, 5), window("r2", 0, 0.0, 5)}, 1.0, {});
  EXPECT_DOUBLE_EQ(f.weights[0], 0.5);
  EXPECT_DOUBLE_EQ(f.weights[1], 0.5);
}

}  // namespace
}  // namespace digfleet::scenarios
