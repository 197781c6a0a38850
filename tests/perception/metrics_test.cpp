#include "digfleet/perception/metrics.hpp"

#include <gtest/gtest.h>

namespace digfleet::perception {
namespace {

TEST(Metrics, SuccessRateCountsExactMatches) {
  EXPECT_DOUBLE_EQ(success_rate({0, 1, 2, 3}, {0, 1, 0, 3}), 0.75);
  EXPECT_DOUBLE_EQ(success_rate({}, {}), 0.0);
}

TEST(Metrics, DwaWeighsFarClipsMoreAndIsNormalized) {
  // Weights at 2, 16 and 30 m: 1, 1.8, 2.6. Right at 2 and 30 m, wrong at 16 m:
  // (1 + 2.6) / (1 + 1.8 + 2.6) = 3.6 / 5.4.
  EXPECT_DOUBLE_EQ(dwa_weight(2.0), 1.0);
  EXPECT_DOUBLE_EQ(dwa_weight(30.0), 2.6);
  EXPECT_NEAR(distance_weighted_accuracy({1, 2, 3}, {1, 0, 3}, {2.0, 16.0, 30.0}), 3.6 / 5.4,
              1e-12);
  EXPECT_DOUBLE_EQ(distance_weighted_accuracy({1, 2}, {1, 2}, {30.0, 30.0}), 1.0);
}

TEST(Metrics, GssAveragesTheStableFractionPerVideo) {
  // Video 0: 3 of 4 windows right; video 1: 1 of 2. GSS = (0.75 + 0.5) / 2.
  EXPECT_DOUBLE_EQ(gesture_stability_score({{5, 5, 1, 5}, {7, 2}}, {5, 7}), 0.625);
}

TEST(Metrics, MacroF1MatchesAHandComputedConfusion) {
  // truth 0,0,1,1,2 predicted 0,1,1,1,0: class 0 TP 1 FP 1 FN 1 -> F1 0.5;
  // class 1 TP 2 FP 1 FN 0 -> 0.8; class 2 TP 0 FN 1 -> 0. Mean 1.3 / 3.
  const auto m = confusion_matrix({0, 0, 1, 1, 2}, {0, 1, 1, 1, 0}, 3);
  EXPECT_EQ(m[0][0], 1);
  EXPECT_EQ(m[0][1], 1);
  EXPECT_EQ(m[2][0], 1);
  EXPECT_NEAR(macro_f1(m), 1.3 / 3.0, 1e-12);
}

TEST(Metrics, MeanAveragePrecisionMatchesAHandComputedRanking) {
  // Class 0 scores rank clips 0 (pos), 2 (neg), 1 (pos): AP = (1/1 + 2/3) / 2 = 5/6.
  // Class 1 ranks clip 2 (pos) first: AP = 1.
  const std::vector<std::vector<double>> scores = {{0.9, 0.1}, {0.5, 0.5}, {0.6, 0.8}};
  EXPECT_NEAR(mean_average_precision(scores, {0, 0, 1}, 2), (5.0 / 6.0 + 1.0) / 2.0, 1e-12);
}

}  // namespace
}  // namespace digfleet::perception

namespace digfleet::perception {
namespace {

TEST(AccuracyByDistance, FiveMetreBandsToThirtyThenTenMetreBands) {
  const std::vector<int> truth = {1, 1, 2, 3, 4};
  const std::vector<int> predicted = {1, 0, 2, 3, 0};
  const std::vector<double> distances = {2.0, 4.9, 12.0, 30.0, 41.0};
  const auto bands = accuracy_by_distance(truth, predicted, distances);
  ASSERT_EQ(bands.size(), 8U);  // 0-5 ... 25-30, 30-40, 40-50
  EXPECT_EQ(bands[0].clips, 2);
  EXPECT_EQ(bands[0].accuracy, 0.5);
  EXPECT_EQ(bands[2].clips, 1);
  EXPECT_EQ(bands[2].accuracy, 1.0);
  EXPECT_EQ(bands[1].clips, 0);
  EXPECT_EQ(bands[6].min_m, 30.0);
  EXPECT_EQ(bands[6].max_m, 40.0);
  EXPECT_EQ(bands[6].clips, 1);
  EXPECT_EQ(bands[7].accuracy, 0.0);
  EXPECT_EQ(bands[7].clips, 1);
  EXPECT_TRUE(accuracy_by_distance({}, {}, {}).empty());
}

}  // namespace
}  // namespace digfleet::perception
