#include "digfleet/perception/stream_recognizer.hpp"

#include <algorithm>
#include <chrono>

namespace digfleet::perception {

FrontEndConfig front_end_for(const ModelConfig& model, FrontEndConfig front_end) {
  front_end.selection.frames = model.frames;
  front_end.selection.time_weight = model.selection_time_weight;
  front_end.tensor.crop.size_px = model.size;
  front_end.tensor.flow_preset = model.flow_preset;
  front_end.camera_motion.compensate = model.compensate_camera_motion;
  return front_end;
}

StreamRecognizer::StreamRecognizer(std::shared_ptr<const GestureModel> model,
                                   std::shared_ptr<PersonDetector> detector,
                                   RecognizerConfig config)
    : model_(std::move(model)), config_(config), averager_(config.average_windows) {
  config_.streaming.front_end = front_end_for(model_->config(), config_.streaming.front_end);
  if (config_.flow_preset) config_.streaming.front_end.tensor.flow_preset = *config_.flow_preset;
  config_.streaming.front_end.camera_motion.compensate = config_.compensate_camera_motion;
  front_end_ = std::make_unique<StreamingFrontEnd>(std::move(detector), config_.streaming);
}

Result<StreamRecognizer> StreamRecognizer::create(const std::filesystem::path& model_file,
                                                  std::shared_ptr<PersonDetector> detector,
                                                  RecognizerConfig config) {
  if (!detector) return Error{"recognizer: no person detector given"};
  auto model = GestureModel::load(model_file);
  if (!model) return model.error();
  set_inference_threads(config.threads);
  return StreamRecognizer(std::make_shared<const GestureModel>(std::move(*model)),
                          std::move(detector), config);
}

std::optional<ClassProbabilities> WindowAverager::push(
    const std::optional<ClassProbabilities>& window) {
  if (!window) {
    recent_.clear();
    return std::nullopt;
  }
  recent_.push_back(*window);
  while (static_cast<int>(recent_.size()) > windows_) recent_.pop_front();
  return mean_probabilities({recent_.begin(), recent_.end()});
}

std::optional<WindowScores> StreamRecognizer::push(const cv::Mat& bgr, double time_s) {
  const auto started = std::chrono::steady_clock::now();
  auto output = front_end_->push(bgr, time_s);
  if (!output) return std::nullopt;
  WindowScores scores;
  scores.time_s = output->time_s;
  std::optional<ClassProbabilities> window;
  if (output->tensor.ok()) {
    auto prediction = model_->predict(output->tensor.value());
    if (prediction.ok()) {
      window = prediction->probabilities;
      scores.distance_m = output->tensor.value().distance_m;
    }
  }
  if (const auto mean = averager_.push(window)) {
    const Prediction p = prediction_from(*mean);
    scores.person_found = true;
    scores.probabilities = p.probabilities;
    scores.window_probabilities = *window;
    scores.label = p.label;
    scores.confidence = p.confidence;
  } else {
    scores.probabilities.fill(0.0);
    scores.probabilities[kClassCount - 1] = 1.0;
    scores.window_probabilities = scores.probabilities;
    scores.confidence = 1.0;
  }
  scores.latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return scores;
}

}  // namespace digfleet::perception
