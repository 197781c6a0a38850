#include "digfleet/perception/motion_cue.hpp"

#include <gtest/gtest.h>

#include "digfleet/perception/person_search.hpp"

namespace digfleet::perception {
namespace {

// Two 120 x 160 frames: the second is 5 grey levels brighter everywhere (sensor flicker) and
// 45 brighter in the 20 x 40 px patch at (100, 30), where someone moved.
std::pair<cv::Mat, cv::Mat> flicker_and_a_mover() {
  cv::Mat before(120, 160, CV_8UC3, cv::Scalar(50, 50, 50));
  cv::Mat after = before + cv::Scalar(5, 5, 5);
  after(cv::Rect(100, 30, 20, 40)) += cv::Scalar(40, 40, 40);
  return {after, before};
}

TEST(BoxMotion, IsTheMeanChangeInTheBoxLessTheFramesMedian) {
  const auto [after, before] = flicker_and_a_mover();
  const std::vector<Detection> boxes = {
      {cv::Rect2d(100, 30, 20, 40), 0.5},  // the mover: 45 - 5
      {cv::Rect2d(10, 10, 20, 40), 0.9},   // static: 5 - 5
      {cv::Rect2d(100, 30, 40, 40), 0.5},  // half mover, half static: (45 + 5) / 2 - 5
  };
  const auto motion = box_motion(after, before, boxes);
  ASSERT_EQ(motion.size(), 3u);
  EXPECT_DOUBLE_EQ(motion[0], 40.0);
  EXPECT_DOUBLE_EQ(motion[1], 0.0);
  EXPECT_DOUBLE_EQ(motion[2], 20.0);
}

TEST(BoxMotion, ClipsBoxesToTheFrameAndGivesZeroOutsideOrForFramesOfAnotherSize) {
  const auto [after, before] = flicker_and_a_mover();
  const std::vector<Detection> boxes = {
      {cv::Rect2d(100, -10, 20, 80), 0.5},  // clipped to rows 0..69: 40 of its 70 rows moved
      {cv::Rect2d(500, 500, 20, 40), 0.5},  // outside
  };
  const auto motion = box_motion(after, before, boxes);
  EXPECT_NEAR(motion[0], (40.0 * 45 + 30.0 * 5) / 70 - 5, 1e-9);
  EXPECT_DOUBLE_EQ(motion[1], 0.0);
  const cv::Mat other(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_EQ(box_motion(after, other, boxes), (std::vector<double>{0.0, 0.0}));
}

TEST(RankByMotion, OrdersByScorePlusWeightedCappedMotionKeepingScores) {
  const std::vector<Detection> detections = {
      {cv::Rect2d(0, 0, 1, 1), 0.9}, {cv::Rect2d(1, 0, 1, 1), 0.6}, {cv::Rect2d(2, 0, 1, 1), 0.7}};
  // Keys: 0.9 + 0, 0.6 + 0.5 * min(1, 16 / 8) = 1.1, 0.7 + 0.5 * 2 / 8 = 0.825.
  const auto ranked = rank_by_motion(detections, {0.0, 16.0, 2.0}, 0.5, 8.0);
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].box.x, 1);
  EXPECT_EQ(ranked[1].box.x, 0);
  EXPECT_EQ(ranked[2].box.x, 2);
  EXPECT_DOUBLE_EQ(ranked[0].score, 0.6);
  // Weight 0, or motion for another number of detections: the order as it was.
  EXPECT_EQ(rank_by_motion(detections, {0.0, 16.0, 2.0}, 0.0, 8.0)[0].box.x, 0);
  EXPECT_EQ(rank_by_motion(detections, {16.0}, 0.5, 8.0)[0].box.x, 0);
}

TEST(RankByMotion, APartOfAMovingPersonDoesNotOutrankTheWhole) {
  // The whole person (score 0.8) and its waving arm (0.5, inside it, moving most); a static
  // structure elsewhere (0.9).
  const std::vector<Detection> detections = {{cv::Rect2d(100, 0, 20, 40), 0.9},
                                             {cv::Rect2d(0, 0, 20, 40), 0.8},
                                             {cv::Rect2d(10, 5, 10, 10), 0.5}};
  const auto ranked = rank_by_motion(detections, {0.0, 3.0, 12.0}, 0.3, 4.0);
  // Keys: 0.9, 0.8 + 0.3 (the arm's motion, shared), 0.5 + 0.3.
  EXPECT_EQ(ranked[0].box, cv::Rect2d(0, 0, 20, 40));
  EXPECT_EQ(ranked[1].box, cv::Rect2d(100, 0, 20, 40));
  EXPECT_EQ(ranked[2].box, cv::Rect2d(10, 5, 10, 10));
}

TEST(MotionReference, IsTheFrameTheGapLaterElseEarlierElseNone) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 5; ++i) frames.emplace_back(1, 1, CV_8UC1, cv::Scalar(i));
  const auto value = [&](int index, int gap) {
    const cv::Mat reference = motion_reference(frames, index, gap);
    return reference.empty() ? -1 : static_cast<int>(reference.at<std::uint8_t>(0, 0));
  };
  EXPECT_EQ(value(0, 3), 3);
  EXPECT_EQ(value(1, 3), 4);
  EXPECT_EQ(value(2, 3), -1);  // 5 is past the end, -1 before the start
  EXPECT_EQ(value(3, 3), 0);
  EXPECT_EQ(value(4, 3), 1);
}

TEST(MotionReference, TheIndexFormFollowsTheSameRule) {
  EXPECT_EQ(motion_reference_index(0, 3, 5), 3);
  EXPECT_EQ(motion_reference_index(2, 3, 5), std::nullopt);
  EXPECT_EQ(motion_reference_index(4, 3, 5), 1);
  EXPECT_EQ(motion_reference_index(0, 0, 1), 0);  // no gap: the frame itself
}

// Sees a static, person-shaped thing at (10, 10) with a high score and the mover lower.
class TwoCandidates final : public PersonDetector {
 public:
  Result<std::vector<Detection>> detect(const cv::Mat&) override {
    return std::vector<Detection>{{cv::Rect2d(10, 10, 20, 40), 0.9},
                                  {cv::Rect2d(100, 30, 20, 40), 0.6}};
  }
  std::string name() const override { return "two-candidates"; }
};

TEST(PersonSearch, StartsOnTheMovingCandidateWhenMotionIsWeighed) {
  const auto [after, before] = flicker_and_a_mover();
  TwoCandidates detector;
  PersonSearchConfig config;
  config.acquisition.motion_weight = 0.5;
  PersonSearch by_motion(detector, config);
  auto moving = by_motion.next(after, before);
  ASSERT_TRUE(moving.ok());
  EXPECT_EQ(*moving, cv::Rect2d(100, 30, 20, 40));

  PersonSearch without_reference(detector, config);  // no reference frame: the score alone
  EXPECT_EQ(*without_reference.next(after).value(), cv::Rect2d(10, 10, 20, 40));
  PersonSearch by_score(detector, {});  // weight 0: the score alone
  EXPECT_EQ(*by_score.next(after, before).value(), cv::Rect2d(10, 10, 20, 40));
}

}  // namespace
}  // namespace digfleet::perception
