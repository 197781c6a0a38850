// The CNN detector's training samples: the crop's placement, and hard negatives mined with a
// detector.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "detector/training_samples.hpp"

namespace digfleet::perception::detector {
namespace {

TEST(TrainingCropOrigins, HoldTheSpanWhereItFits) {
  // [40, 60) in a 64 px crop: origins 0 (60 - 64, clamped) to 40.
  EXPECT_EQ(origins_holding(40, 60, 64, 200).first, 0);
  EXPECT_EQ(origins_holding(40, 60, 64, 200).last, 40);
  // Near the far edge the last origin is the image's.
  EXPECT_EQ(origins_holding(180, 200, 64, 150).first, 136);
  EXPECT_EQ(origins_holding(180, 200, 64, 150).last, 150);
  // A span longer than the crop: the one origin that ends the crop with the span's end.
  EXPECT_EQ(origins_holding(10, 100, 64, 200).first, 36);
  EXPECT_EQ(origins_holding(10, 100, 64, 200).last, 36);
  // Fractional edges round outwards.
  EXPECT_EQ(origins_holding(40.5, 59.5, 64, 200).first, 0);
  EXPECT_EQ(origins_holding(40.5, 59.5, 64, 200).last, 40);
}

TEST(HardNegatives, AreConfidentDetectionsThatCoverNoPerson) {
  const cv::Rect2d person(100, 100, 20, 60);
  const std::vector<Detection> found = {
      {cv::Rect2d(101, 100, 20, 60), 0.9},   // the person
      {cv::Rect2d(300, 50, 25, 70), 0.5},    // a confuser
      {cv::Rect2d(100, 100, 40, 120), 0.4},  // a box four times the person's area: IoU 0.25
      {cv::Rect2d(10, 10, 20, 60), 0.2},     // too weak
  };
  const auto confusers = hard_negatives(found, {person}, 0.3, 0.3);
  ASSERT_EQ(confusers.size(), 2u);
  EXPECT_EQ(confusers[0], cv::Rect2d(300, 50, 25, 70));
  EXPECT_EQ(confusers[1], cv::Rect2d(100, 100, 40, 120));
  // In a frame without a person every confident detection is one.
  EXPECT_EQ(hard_negatives(found, {}, 0.3, 0.3).size(), 3u);
}

// A grey 640 x 480 frame with a green person at (500, 300) and a red confuser at (20, 20).
const cv::Rect2d kPaintedConfuser(20, 20, 40, 80);
TrainingFrame painted_frame() {
  TrainingFrame frame;
  frame.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  frame.people = {cv::Rect2d(500, 300, 20, 60)};
  cv::rectangle(frame.bgr, cv::Rect(500, 300, 20, 60), cv::Scalar(0, 255, 0), cv::FILLED);
  cv::rectangle(frame.bgr, cv::Rect(20, 20, 40, 80), cv::Scalar(0, 0, 255), cv::FILLED);
  return frame;
}

int red_pixels(const cv::Mat& bgr) {
  int n = 0;
  bgr.forEach<cv::Vec3b>([&](const cv::Vec3b& p, const int*) {
    if (p[2] > p[1] + 60) ++n;
  });
  return n;
}

TEST(TrainingCrop, CutAroundAConfuserHoldsItWholeAndNotTheFarPerson) {
  const TrainingFrame frame = painted_frame();
  Rng rng(7);
  for (int draw = 0; draw < 40; ++draw) {
    const TrainingFrame crop = training_crop(frame, 256, 0.0, kPaintedConfuser, rng);
    ASSERT_EQ(crop.bgr.size(), cv::Size(256, 256));
    // The frame is scaled by exp(u), |u| <= 0.1: the confuser covers at least 40 x 80 e^-0.2 px,
    // less a pixel of interpolation at each edge.
    EXPECT_GE(red_pixels(crop.bgr), static_cast<int>(38 * 78 * std::exp(-0.2))) << draw;
    EXPECT_TRUE(crop.people.empty()) << draw;  // the person is 440 px away
  }
}

TEST(TrainingCrop, IsAFunctionOfTheSeed) {
  const TrainingFrame frame = painted_frame();
  Rng a(11), b(11);
  for (int draw = 0; draw < 5; ++draw) {
    const TrainingFrame x = training_crop(frame, 128, 0.3, std::nullopt, a);
    const TrainingFrame y = training_crop(frame, 128, 0.3, std::nullopt, b);
    EXPECT_EQ(cv::norm(x.bgr, y.bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(x.people, y.people);
  }
}

// Answers each whole-frame search with the next scripted list, or fails on an empty one.
class ScriptedDetector final : public PersonDetector {
 public:
  explicit ScriptedDetector(std::vector<std::vector<Detection>> script)
      : script_(std::move(script)) {}
  Result<std::vector<Detection>> detect(const cv::Mat&) override {
    if (next_ >= script_.size() || script_[next_].empty()) return Error{"scripted: no answer"};
    return script_[next_++];
  }
  std::string name() const override { return "scripted"; }

 private:
  std::vector<std::vector<Detection>> script_;
  std::size_t next_ = 0;
};

TEST(HardNegativeMining, KeepsEachFramesConfusersInFrameOrder) {
  const cv::Mat grey(48, 64, CV_8UC3, cv::Scalar::all(128));
  const cv::Rect2d person(10, 10, 8, 24), post(40, 5, 6, 30), car(30, 30, 20, 10);
  const std::vector<TrainingFrame> frames = {{grey, {person}}, {grey, {}}, {grey, {person}}};
  ScriptedDetector detector(
      {{{person, 0.9}, {post, 0.6}}, {{car, 0.4}, {post, 0.35}}, {{person, 0.8}, {car, 0.1}}});
  std::vector<std::size_t> progress;
  auto pool = mine_hard_negatives(
      frames, detector, 0.3, 0.3,
      [&](std::size_t searched, std::size_t found) { progress.push_back(searched * 10 + found); });
  ASSERT_TRUE(pool.ok()) << pool.error().message;
  EXPECT_EQ(*pool, (std::vector<Confuser>{{0, post}, {1, car}, {1, post}}));
  EXPECT_EQ(progress, (std::vector<std::size_t>{11, 23, 33}));

  ScriptedDetector failing({{{post, 0.6}}, {}});
  auto failed = mine_hard_negatives(frames, failing, 0.3, 0.3);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "hard negatives, training frame 1: scripted: no answer");
}

}  // namespace
}  // namespace digfleet::perception::detector
