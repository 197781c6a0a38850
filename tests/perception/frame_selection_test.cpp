#include "digfleet/perception/frame_selection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "digfleet/perception/video_source.hpp"
#include "test_support.hpp"

namespace digfleet::perception {
namespace {

std::vector<cv::Mat> generated_window(int frames) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 1, frames);
  auto source = open_video_file(data / "clips/train_000000.avi");
  std::vector<cv::Mat> images;
  auto decoded = read_all(**source);
  for (auto& f : decoded.value()) images.push_back(f.image);
  return images;
}

TEST(FrameSelection, ReturnsRDistinctFramesInTimeOrder) {
  const auto window = generated_window(84);
  const auto features = AppearanceMotionEmbedder().embed(window);
  ASSERT_EQ(features.size(), 84u);
  auto chosen = select_representative_frames(features, {});
  ASSERT_TRUE(chosen.ok()) << chosen.error().message;
  ASSERT_EQ(chosen->size(), 8u);
  EXPECT_TRUE(std::is_sorted(chosen->begin(), chosen->end()));
  EXPECT_EQ(std::set<int>(chosen->begin(), chosen->end()).size(), 8u);
  EXPECT_GE(chosen->front(), 0);
  EXPECT_LT(chosen->back(), 84);
  // Time is a feature, so the selection spans the window.
  EXPECT_LT(chosen->front(), 21);
  EXPECT_GT(chosen->back(), 63);
}

TEST(FrameSelection, ThumbnailsKeptAlongAStreamEmbedEachWindowAsItsFramesDo) {
  const auto frames = generated_window(30);
  std::vector<cv::Mat> thumbnails;
  for (const auto& f : frames) thumbnails.push_back(AppearanceMotionEmbedder::thumbnail(f));
  for (const int start : {0, 7}) {
    const std::vector<cv::Mat> window(frames.begin() + start, frames.begin() + start + 20);
    const std::vector<cv::Mat> kept(thumbnails.begin() + start, thumbnails.begin() + start + 20);
    EXPECT_EQ(AppearanceMotionEmbedder::embed_thumbnails(kept),
              AppearanceMotionEmbedder().embed(window))
        << start;
  }
  // Before standardization the first frame has no motion: its motion dimensions are the lowest.
  const auto features =
      AppearanceMotionEmbedder::embed_thumbnails({thumbnails.begin() + 7, thumbnails.begin() + 27});
  for (std::size_t d = 16 * 12; d < features.front().size(); ++d) {
    for (const auto& v : features) EXPECT_LE(features.front()[d], v[d]) << d;
  }
}

// The longest run of frames, from the window's start to its end, that holds no chosen frame.
int longest_stretch_without_a_chosen_frame(const std::vector<int>& chosen, int window) {
  int longest = 0, previous = -1;
  for (const int f : chosen) longest = std::max(longest, f - previous - 1), previous = f;
  return std::max(longest, window - previous - 1);
}

// Weighting time above appearance (preprocess --time-weight 16) spreads the frames over the
// window: the clusters become stretches of consecutive frames, each still represented by the
// member nearest its centroid (eq. 2), so the window's start is represented too.
TEST(FrameSelection, ALargerTimeWeightSpreadsTheFramesOverTheWindow) {
  const auto features = AppearanceMotionEmbedder().embed(generated_window(84));
  const auto by_appearance = select_representative_frames(features, {});
  FrameSelectionConfig config;
  config.time_weight = 16.0;
  const auto spread = select_representative_frames(features, config);
  ASSERT_TRUE(by_appearance.ok() && spread.ok());
  EXPECT_LT(longest_stretch_without_a_chosen_frame(*spread, 84),
            longest_stretch_without_a_chosen_frame(*by_appearance, 84));
  EXPECT_GE(by_appearance->front(), 84 / 8);
  EXPECT_LT(spread->front(), 84 / 8);
}

TEST(FrameSelection, IsDeterministicForASeed) {
  const auto features = AppearanceMotionEmbedder().embed(generated_window(30));
  FrameSelectionConfig config;
  config.seed = 9;
  EXPECT_EQ(select_representative_frames(features, config).value(),
            select_representative_frames(features, config).value());
}

// Features that drift through a window as a gesture's do, with noise: a function of the seed
// alone (std::mt19937's raw outputs are fixed by the standard).
std::vector<std::vector<float>> drifting_features(int frames, int dims, unsigned seed) {
  std::mt19937 random(seed);
  auto uniform = [&random] { return static_cast<float>(random() >> 8) * 0x1p-24f; };
  std::vector<float> position(static_cast<std::size_t>(dims));
  for (float& p : position) p = uniform();
  std::vector<std::vector<float>> out;
  for (int f = 0; f < frames; ++f) {
    for (float& p : position) p += 0.1f * (uniform() - 0.5f);
    std::vector<float> v = position;
    for (float& x : v) x += 0.05f * uniform();
    out.push_back(std::move(v));
  }
  return out;
}

// The frames chosen, recorded from the straightforward K-means (every point's distance to every
// centre summed in full, 2026-12-21): a faster assignment must choose exactly these.
TEST(FrameSelection, ChoosesTheRecordedFramesForFixedWindows) {
  struct Case {
    int frames;
    unsigned feature_seed;
    double time_weight;
    std::uint64_t seed;
    std::vector<int> expected;
  };
  const std::vector<Case> cases = {
      {84, 1, 0.0, 1, {7, 22, 33, 45, 54, 63, 72, 80}},
      {84, 1, 1.0, 1, {6, 19, 33, 45, 55, 64, 74, 80}},
      {84, 2, 4.0, 3, {4, 14, 24, 37, 48, 58, 69, 79}},
      {84, 3, 16.0, 1, {6, 19, 33, 44, 55, 65, 73, 80}},
      {84, 4, 16.0, 7, {3, 12, 22, 33, 44, 56, 67, 78}},
      {20, 5, 1.0, 2, {1, 5, 7, 10, 13, 15, 17, 19}},
      {20, 6, 16.0, 1, {1, 3, 6, 10, 12, 15, 17, 18}},
      {8, 7, 1.0, 1, {0, 1, 2, 3, 4, 5, 6, 7}},
  };
  for (const Case& c : cases) {
    FrameSelectionConfig config;
    config.time_weight = c.time_weight;
    config.seed = c.seed;
    const auto chosen =
        select_representative_frames(drifting_features(c.frames, 385, c.feature_seed), config);
    ASSERT_TRUE(chosen.ok()) << chosen.error().message;
    EXPECT_EQ(chosen.value(), c.expected) << c.frames << " frames, feature seed " << c.feature_seed
                                          << ", time weight " << c.time_weight;
  }
  // And a generated clip's own features, by appearance and spread over time.
  const auto features = AppearanceMotionEmbedder().embed(generated_window(84));
  FrameSelectionConfig spread;
  spread.time_weight = 16.0;
  EXPECT_EQ(select_representative_frames(features, {}).value(),
            (std::vector<int>{19, 36, 45, 57, 71, 78, 79, 81}));
  EXPECT_EQ(select_representative_frames(features, spread).value(),
            (std::vector<int>{6, 19, 30, 44, 55, 67, 77, 78}));
}

TEST(FrameSelection, HandlesIdenticalFramesAndTheMinimumWindow) {
  const std::vector<std::vector<float>> same(8, std::vector<float>(4, 0.5f));
  auto chosen = select_representative_frames(same, {});
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ(chosen.value(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(FrameSelection, RejectsNoLloydIterations) {
  const std::vector<std::vector<float>> window(8, std::vector<float>(4, 0.f));
  FrameSelectionConfig config;
  config.max_iterations = 0;
  auto chosen = select_representative_frames(window, config);
  ASSERT_FALSE(chosen.ok());
  EXPECT_EQ(chosen.error().message, "frame selection: max_iterations must be at least 1, not 0");
}

TEST(FrameSelection, RejectsAWindowShorterThanR) {
  const std::vector<std::vector<float>> few(5, std::vector<float>(4, 0.f));
  auto chosen = select_representative_frames(few, {});
  ASSERT_FALSE(chosen.ok());
  EXPECT_EQ(chosen.error().message, "frame selection: the window has 5 frames, fewer than r = 8");
}

}  // namespace
}  // namespace digfleet::perception
