// The shipped recognizer of the runner: DiG-Net on the rendered pixels of each robot's camera.

#include "digfleet/perception/detector_file.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/scenarios/runner.hpp"

namespace digfleet::scenarios {
namespace {

class DigNetRecognizer final : public WindowRecognizer {
 public:
  explicit DigNetRecognizer(perception::StreamRecognizer recognizer)
      : recognizer_(std::move(recognizer)) {}
  std::optional<perception::WindowScores> push(const sim2d::CameraFrame& frame,
                                               const sim2d::World&) override {
    return recognizer_.push(frame.image, frame.time_s);
  }

 private:
  perception::StreamRecognizer recognizer_;
};

}  // namespace

Result<RecognizerFactory> make_dignet_recognizers(const Scenario& scenario) {
  Result<perception::GestureModel> model = perception::GestureModel::load(scenario.model_file);
  if (!model) return Error{"model: " + model.error().message};
  Result<perception::DetectorFactory> detectors =
      perception::load_detector_file(scenario.detector_file);
  if (!detectors) return Error{"detector: " + detectors.error().message};
  auto shared_model = std::make_shared<const perception::GestureModel>(std::move(model.value()));
  perception::RecognizerConfig config;
  config.streaming.stride = scenario.recognizer.stride;
  config.streaming.window_frames = scenario.recognizer.window_frames;
  config.threads = scenario.recognizer.threads;
  config.average_windows = scenario.recognizer.average_windows;
  perception::set_inference_threads(config.threads);
  return RecognizerFactory([shared_model, detectors = std::move(detectors).value(), config](
                               const std::string&) -> Result<std::unique_ptr<WindowRecognizer>> {
    std::shared_ptr<perception::PersonDetector> detector = detectors();
    return std::unique_ptr<WindowRecognizer>(std::make_unique<DigNetRecognizer>(
        perception::StreamRecognizer(shared_model, std::move(detector), config)));
  });
}

Result<std::unique_ptr<perception::VideoSource>> open_live_camera(int index) {
  if (index < 0) return Error{"--camera " + std::to_string(index) + ": the index must be >= 0"};
  Result<std::unique_ptr<perception::VideoSource>> source = perception::open_camera(index);
  if (!source) {
    return Error{"--camera " + std::to_string(index) + ": " + source.error().message +
                 " (is a webcam connected at /dev/video" + std::to_string(index) +
                 " and readable by this user?)"};
  }
  return source;
}

}  // namespace digfleet::scenarios
