#include "digfleet/perception/frame_lookahead.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "digfleet/perception/motion_cue.hpp"

namespace digfleet::perception {
namespace {

// Frame i is a 4 x 4 image of grey level i; the source fails at frame `fails_at` (if >= 0).
class NumberedFrames final : public VideoSource {
 public:
  NumberedFrames(int frames, int fails_at = -1) : frames_(frames), fails_at_(fails_at) {}
  Result<std::optional<Frame>> next() override {
    if (next_ == fails_at_)
      return Error{"numbered: frame " + std::to_string(next_) + " is corrupt"};
    if (next_ >= frames_) return std::optional<Frame>{};
    Frame frame{cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(next_)), next_, next_ / 21.0};
    ++next_;
    return std::optional<Frame>{std::move(frame)};
  }
  double fps() const override { return 21.0; }
  cv::Size size() const override { return {4, 4}; }
  std::string name() const override { return "numbered"; }

 private:
  int frames_, fails_at_, next_ = 0;
};

int grey(const cv::Mat& image) {
  return image.empty() ? -1 : image.at<cv::Vec3b>(0, 0)[0];
}

TEST(FrameLookahead, GivesEachFrameAndMotionReferencesAsAWholeClipWouldHoldingAFewFrames) {
  constexpr int kFrames = 20, kReach = 3;
  std::vector<cv::Mat> whole;
  for (int i = 0; i < kFrames; ++i) whole.emplace_back(4, 4, CV_8UC3, cv::Scalar::all(i));
  NumberedFrames source(kFrames);
  FrameLookahead frames(source, kReach);
  for (int i = 0; i < kFrames; ++i) {
    auto frame = frames.at(i);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    ASSERT_NE(*frame, nullptr);
    EXPECT_EQ(grey(**frame), i);
    auto reference = frames.reference(i);
    ASSERT_TRUE(reference.ok());
    EXPECT_EQ(grey(*reference), grey(motion_reference(whole, i, kReach))) << "frame " << i;
    EXPECT_LE(frames.held(), 2 * kReach + 1);
  }
  auto past_the_end = frames.at(kFrames);
  ASSERT_TRUE(past_the_end.ok());
  EXPECT_EQ(*past_the_end, nullptr);
}

TEST(FrameLookahead, AClipShorterThanTheReachHasNoReference) {
  NumberedFrames source(2);
  FrameLookahead frames(source, 3);
  ASSERT_TRUE(frames.at(0).ok());
  auto reference = frames.reference(0);
  ASSERT_TRUE(reference.ok());
  EXPECT_TRUE(reference->empty());
}

TEST(FrameLookahead, PassesOnTheSourcesErrorAtTheFrameWhereItFails) {
  NumberedFrames source(10, /*fails_at=*/5);
  FrameLookahead frames(source, 3);
  ASSERT_TRUE(frames.at(0).ok());
  ASSERT_TRUE(frames.at(1).ok());
  auto reference = frames.reference(2);  // needs frame 5
  ASSERT_FALSE(reference.ok());
  EXPECT_EQ(reference.error().message, "numbered: frame 5 is corrupt");
}

}  // namespace
}  // namespace digfleet::perception
