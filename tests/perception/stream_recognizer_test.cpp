// The streaming recognizer: windows of the last n frames through the front end and the model,
// and the average over the last windows that found the person.

#include "digfleet/perception/stream_recognizer.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "centre_detector.hpp"
#include "tiny_model.hpp"

namespace digfleet::perception {
namespace {

using testing_support::CountingCentreDetector;

std::vector<cv::Mat> noise_frames(int count) {
  cv::RNG rng(7);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) {
    cv::Mat frame(120, 160, CV_8UC3);
    rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
    frames.push_back(frame);
  }
  return frames;
}

TEST(FrontEndFor, TakesTheModelsFramesSelectionAndCropSizeAndKeepsTheRest) {
  ModelConfig model;
  model.frames = 4;
  model.size = 32;
  model.selection_time_weight = 16.0;
  FrontEndConfig base;
  base.steady_boxes = false;
  base.selection.seed = 9;
  const FrontEndConfig front_end = front_end_for(model, base);
  EXPECT_EQ(front_end.selection.frames, 4);
  EXPECT_EQ(front_end.selection.time_weight, 16.0);
  EXPECT_EQ(front_end.tensor.crop.size_px, 32);
  EXPECT_FALSE(front_end.steady_boxes);
  EXPECT_EQ(front_end.selection.seed, 9u);
  EXPECT_EQ(front_end_for(ModelConfig{}).selection.time_weight, FrameSelectionConfig{}.time_weight);
}

TEST(FrontEndFor, ComputesFlowWithThePresetTheModelLearnt) {
  ModelConfig model;
  model.flow_preset = FlowPreset::kFast;
  EXPECT_EQ(front_end_for(model).tensor.flow_preset, FlowPreset::kFast);
  EXPECT_EQ(front_end_for(ModelConfig{}).tensor.flow_preset, FlowPreset::kMedium);
}

TEST(FrontEndFor, TakesTheCamerasMotionOutOnlyForAModelThatLearntSo) {
  ModelConfig model;
  EXPECT_FALSE(front_end_for(model).camera_motion.compensate);
  model.compensate_camera_motion = true;
  EXPECT_TRUE(front_end_for(model).camera_motion.compensate);
}

struct Stream {
  std::shared_ptr<CountingCentreDetector> detector;
  StreamRecognizer recognizer;
};

Stream make_stream(const std::shared_ptr<const GestureModel>& model, int average_windows) {
  RecognizerConfig config;
  config.streaming.window_frames = 8;
  config.streaming.stride = 2;
  config.average_windows = average_windows;
  auto detector = std::make_shared<CountingCentreDetector>();
  return {detector, StreamRecognizer(model, detector, config)};
}

std::shared_ptr<const GestureModel> tiny_model() {
  auto model = GestureModel::create(testing_support::tiny_model_config(), 3);
  EXPECT_TRUE(model.ok());
  return std::make_shared<const GestureModel>(std::move(*model));
}

TEST(StreamRecognizer, ComputesFlowWithTheModelsPresetUnlessTheConfigurationNamesOne) {
  auto config = testing_support::tiny_model_config();
  config.flow_preset = FlowPreset::kFast;
  auto created = GestureModel::create(config, 3);
  ASSERT_TRUE(created.ok()) << created.error().message;
  const auto model = std::make_shared<const GestureModel>(std::move(*created));
  const auto detector = std::make_shared<CountingCentreDetector>();
  EXPECT_EQ(StreamRecognizer(model, detector).front_end_config().tensor.flow_preset,
            FlowPreset::kFast);
  RecognizerConfig ultrafast;
  ultrafast.flow_preset = FlowPreset::kUltrafast;
  EXPECT_EQ(StreamRecognizer(model, detector, ultrafast).front_end_config().tensor.flow_preset,
            FlowPreset::kUltrafast);
  // A shaking camera's motion is taken out whatever the model learnt, unless told not to.
  EXPECT_FALSE(config.compensate_camera_motion);
  EXPECT_TRUE(StreamRecognizer(model, detector).front_end_config().camera_motion.compensate);
  RecognizerConfig never;
  never.compensate_camera_motion = false;
  EXPECT_FALSE(
      StreamRecognizer(model, detector, never).front_end_config().camera_motion.compensate);
}

ClassProbabilities one_hot(int c) {
  ClassProbabilities p{};
  p[static_cast<std::size_t>(c)] = 1.0;
  return p;
}

TEST(WindowAverager, IsTheMeanOfTheLastWindowsAndNobodyStartsItAgain) {
  WindowAverager average(2);
  EXPECT_EQ(average.push(one_hot(3)), one_hot(3));
  ClassProbabilities half{};
  half[3] = half[5] = 0.5;
  EXPECT_EQ(average.push(one_hot(5)), half);
  EXPECT_EQ(average.push(one_hot(5)), one_hot(5));  // the first window has left the mean
  EXPECT_EQ(average.push(std::nullopt), std::nullopt);
  EXPECT_EQ(average.push(one_hot(3)), one_hot(3));  // nothing from before the gap
  WindowAverager single(0);                         // at least one window
  EXPECT_EQ(single.push(one_hot(1)), one_hot(1));
}

TEST(StreamRecognizer, AveragesTheLastWindowsThatFoundThePerson) {
  const auto model = tiny_model();
  Stream single = make_stream(model, 1), averaged = make_stream(model, 3);
  std::vector<ClassProbabilities> raw;
  int windows = 0;
  const auto frames = noise_frames(20);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const double t = double(i) / 21;
    const auto a = single.recognizer.push(frames[i], t);
    const auto b = averaged.recognizer.push(frames[i], t);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a) continue;
    ASSERT_TRUE(a->person_found && b->person_found);
    raw.push_back(a->probabilities);
    const std::size_t from = raw.size() > 3 ? raw.size() - 3 : 0;
    const ClassProbabilities expected =
        mean_probabilities({raw.begin() + static_cast<long>(from), raw.end()});
    EXPECT_EQ(b->probabilities, expected) << "window " << windows;
    EXPECT_EQ(b->window_probabilities, a->probabilities) << "window " << windows;
    EXPECT_EQ(b->label, prediction_from(expected).label);
    ++windows;
  }
  EXPECT_EQ(windows, 7);               // frames 8, 10, ..., 20
  EXPECT_NE(raw.front(), raw.back());  // the windows differ, so the average is not trivial
}

TEST(StreamRecognizer, AWindowWithoutThePersonStartsTheAverageAgain) {
  const auto model = tiny_model();
  Stream single = make_stream(model, 1), averaged = make_stream(model, 4);
  const auto frames = noise_frames(40);
  bool lost = false, compared_after_loss = false;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const bool sees = i < 12 || i >= 24;
    single.detector->sees = averaged.detector->sees = sees;
    const double t = double(i) / 21;
    const auto a = single.recognizer.push(frames[i], t);
    const auto b = averaged.recognizer.push(frames[i], t);
    if (!a) continue;
    if (!b->person_found) {
      lost = true;
      EXPECT_EQ(b->label, kClassCount - 1);
      continue;
    }
    if (lost && !compared_after_loss) {
      // The first window that finds the person again is its own average.
      EXPECT_EQ(b->probabilities, a->probabilities);
      compared_after_loss = true;
    }
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(compared_after_loss);
}

}  // namespace
}  // namespace digfleet::perception
