#include "digfleet/perception/multi_view.hpp"

#include <gtest/gtest.h>

namespace digfleet::perception {
namespace {

TEST(ViewStarts, SpreadsTheSubWindowsEvenlyFromTheFirstFrameToTheLast) {
  EXPECT_EQ(view_starts(84), (std::vector<int>{0, 7, 14, 21}));
  EXPECT_EQ(view_starts(84, {.views = 3, .view_frames = 63}), (std::vector<int>{0, 21}));
  EXPECT_EQ(view_starts(100, {.views = 4, .view_frames = 50}), (std::vector<int>{0, 25, 50}));
}

TEST(ViewStarts, OneSubWindowSitsInTheMiddle) {
  EXPECT_EQ(view_starts(84, {.views = 2, .view_frames = 64}), (std::vector<int>{10}));
}

TEST(ViewStarts, NoSubWindowsForOneViewOrAClipNoLongerThanAView) {
  EXPECT_TRUE(view_starts(84, {.views = 1, .view_frames = 63}).empty());
  EXPECT_TRUE(view_starts(63).empty());
  EXPECT_TRUE(view_starts(40).empty());
}

TEST(MeanProbabilities, AveragesEachClassOverTheViews) {
  ClassProbabilities a{}, b{};
  a[0] = 1.0;
  b[0] = 0.5;
  b[3] = 0.5;
  const ClassProbabilities mean = mean_probabilities({a, b});
  EXPECT_DOUBLE_EQ(mean[0], 0.75);
  EXPECT_DOUBLE_EQ(mean[3], 0.25);
  EXPECT_DOUBLE_EQ(mean[1], 0.0);
  EXPECT_EQ(mean_probabilities({}), ClassProbabilities{});
}

TEST(PredictionFrom, TakesTheMostProbableClassAndTheFirstOnTies) {
  ClassProbabilities p{};
  p[4] = 0.4;
  p[7] = 0.4;
  p[2] = 0.2;
  const Prediction prediction = prediction_from(p);
  EXPECT_EQ(prediction.label, 4);
  EXPECT_DOUBLE_EQ(prediction.confidence, 0.4);
  EXPECT_EQ(prediction.probabilities, p);
}

}  // namespace
}  // namespace digfleet::perception
