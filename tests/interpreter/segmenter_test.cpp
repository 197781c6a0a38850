#include "digfleet/interpreter/segmenter.hpp"

#include <gtest/gtest.h>

namespace digfleet::interpreter {
namespace {

constexpr double kPeriod = 4.0 / 21;

// A score stream: window i at time i * period, one gesture at a probability, null otherwise.
struct Stream {
  std::vector<ClassScores> windows;
  Stream& hold(int gesture, int count, double probability = 0.9) {
    for (int i = 0; i < count; ++i) {
      ClassScores s;
      s.time_s = static_cast<double>(windows.size()) * kPeriod;
      s.probabilities.fill((1.0 - probability) / (kGestureCount - 1));
      s.probabilities[static_cast<std::size_t>(gesture)] = probability;
      windows.push_back(s);
    }
    return *this;
  }
  Stream& null(int count) { return hold(kNullGesture, count); }
};

std::vector<GestureToken> run(const Stream& stream, SegmenterConfig config = {}) {
  TokenSegmenter segmenter(config);
  std::vector<GestureToken> tokens;
  for (const auto& w : stream.windows) {
    for (const auto& t : segmenter.push(w)) tokens.push_back(t);
  }
  for (const auto& t : segmenter.finish()) tokens.push_back(t);
  return tokens;
}

TEST(Segmenter, AHeldGestureMakesOneTokenNotMany) {
  const auto tokens = run(Stream().null(3).hold(6, 12).null(3));
  ASSERT_EQ(tokens.size(), 1u);
  EXPECT_EQ(tokens[0].gesture, 6);
  EXPECT_NEAR(tokens[0].start_s, 3 * kPeriod, 1e-12);
  EXPECT_NEAR(tokens[0].end_s, 14 * kPeriod, 1e-12);
  EXPECT_NEAR(tokens[0].confidence, 0.9, 1e-12);
}

TEST(Segmenter, FlickerShorterThanTheMinimumDurationMakesNoToken) {
  SegmenterConfig config;
  config.min_duration_s = 0.5;  // 2 windows last 0.38 s
  EXPECT_TRUE(run(Stream().null(3).hold(0, 2).null(3).hold(3, 1).null(2), config).empty());
  EXPECT_EQ(run(Stream().null(3).hold(0, 3).null(3), config).size(), 1u);
}

TEST(Segmenter, OneWindowNeverEntersANonStopGesture) {
  EXPECT_TRUE(run(Stream().null(2).hold(4, 1).null(2)).empty());
}

TEST(Segmenter, NullSeparatesTwoTokensOfTheSameGesture) {
  const auto tokens = run(Stream().hold(6, 4).null(4).hold(6, 4).null(1));
  ASSERT_EQ(tokens.size(), 2u);
  EXPECT_EQ(tokens[0].gesture, 6);
  EXPECT_EQ(tokens[1].gesture, 6);
}

TEST(Segmenter, HysteresisKeepsATokenThroughADip) {
  // Entry needs 0.6; a dip to 0.45 stays above the 0.4 exit threshold.
  const auto tokens = run(Stream().hold(1, 3).hold(1, 2, 0.45).hold(1, 3).null(2));
  ASSERT_EQ(tokens.size(), 1u);
  EXPECT_NEAR(tokens[0].end_s, 7 * kPeriod, 1e-12);
}

TEST(Segmenter, StopIsEmittedAtOnsetWithinOneWindow) {
  TokenSegmenter segmenter;
  Stream stream;
  stream.null(2).hold(kStopGesture, 6, 0.55);
  std::vector<GestureToken> tokens;
  int emitted_at = -1;
  for (std::size_t i = 0; i < stream.windows.size(); ++i) {
    for (const auto& t : segmenter.push(stream.windows[i])) {
      tokens.push_back(t);
      if (emitted_at < 0) emitted_at = static_cast<int>(i);
    }
  }
  for (const auto& t : segmenter.finish()) tokens.push_back(t);
  ASSERT_EQ(tokens.size(), 1u);  // emitted once, at onset, not again at its end
  EXPECT_EQ(tokens[0].gesture, kStopGesture);
  EXPECT_EQ(emitted_at, 2);  // the first stop window
}

TEST(Segmenter, RefractoryTimeSuppressesAnImmediateNewTokenButNotStop) {
  SegmenterConfig config;
  config.refractory_s = 1.0;
  // go-back ends, then move-left starts at once: suppressed within 1 s.
  const auto tokens = run(Stream().hold(0, 4).hold(4, 3).null(3), config);
  ASSERT_EQ(tokens.size(), 1u);
  EXPECT_EQ(tokens[0].gesture, 0);
  const auto with_stop = run(Stream().hold(0, 4).hold(kStopGesture, 2).null(3), config);
  ASSERT_EQ(with_stop.size(), 2u);
  EXPECT_EQ(with_stop[1].gesture, kStopGesture);
}

TEST(Segmenter, OpenSinceIsTheStartOfTheGestureUnderWay) {
  TokenSegmenter segmenter;
  const Stream stream = Stream().null(2).hold(6, 5).null(2).hold(kStopGesture, 2).null(1);
  std::vector<std::optional<double>> open;
  for (const auto& w : stream.windows) {
    (void)segmenter.push(w);
    open.push_back(segmenter.open_since_s());
  }
  EXPECT_FALSE(open[1].has_value());  // null: nothing under way
  for (int i = 2; i <= 6; ++i) {
    ASSERT_TRUE(open[i].has_value()) << i;  // gathering entry windows, then open
    EXPECT_DOUBLE_EQ(*open[i], 2 * kPeriod) << i;
  }
  EXPECT_FALSE(open[7].has_value());  // the token ended
  EXPECT_FALSE(open[9].has_value());  // stop is already emitted at onset
  EXPECT_FALSE(open[11].has_value());
}

TEST(Segmenter, ValidatesItsConfigurationNamingTheField) {
  SegmenterConfig config;
  config.exit_threshold = 0.8;
  const Status status = validate(config);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            "segmenter.exit_threshold must not exceed segmenter.enter_threshold");
  EXPECT_TRUE(validate(SegmenterConfig{}).ok());
}

}  // namespace
}  // namespace digfleet::interpreter
