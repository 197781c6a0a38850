#pragma once
// The streaming recognizer of DESIGN.md: frames in (a robot camera, a video, a webcam), a window
// of the last n frames, the front end (representative frames, person box, crop, flow, depth) and
// DiG-Net out, one set of 13 class probabilities every `stride` frames.

#include <algorithm>
#include <array>
#include <deque>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/front_end.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/multi_view.hpp"

namespace digfleet::perception {

struct RecognizerConfig {
  StreamingConfig streaming;  // window n = 84 frames, a window every 4 frames
  int threads = 1;            // libtorch threads for the model
  // The probabilities emitted are the mean over the last `average_windows` windows that found
  // the person (multi-view testing along the stream: each window selects its own frames); a
  // window without the person starts the average again. 1: each window on its own. 8 (32 frames,
  // 1.5 s at 21 fps) raised the token accuracy of generated 3-5 gesture commands at 2-30 m from
  // 0.13 to 0.68 (docs/results.md); 5 and 12 did less well.
  int average_windows = 8;
  // The flow's DIS preset; nothing: the one the model learnt (model.flow_preset).
  std::optional<FlowPreset> flow_preset;
  // A shaking window has the camera's motion taken out of its crops (camera_motion.hpp), whatever
  // the model learnt: it took the shipped model, trained without, from 56.6 to 61.1 % on the test
  // split, all of it on clips from a shaking camera (docs/results.md, "A shaking camera"); a
  // window that does not shake gives the same tensor either way. false: never.
  bool compensate_camera_motion = true;
};

// The front end's settings a model was trained on, from its configuration: r (model.frames), the
// frame selection's time weight (model.selection_time_weight), the crop size S (model.size), the
// flow's preset (model.flow_preset) and the camera's motion (model.compensate_camera_motion).
// Every front end that feeds a model goes through this, so none of them selects or crops its
// windows otherwise. (pure)
FrontEndConfig front_end_for(const ModelConfig& model, FrontEndConfig front_end = {});

// The mean over a stream's last windows that found the person: multi-view testing along the
// stream (RecognizerConfig::average_windows). A window without the person starts it again.
class WindowAverager {
 public:
  explicit WindowAverager(int windows) : windows_(std::max(1, windows)) {}
  // This window's probabilities, or nothing when it found nobody; returns the mean so far, or
  // nothing (certain null) when nobody was found.
  std::optional<ClassProbabilities> push(const std::optional<ClassProbabilities>& window);

 private:
  int windows_;
  std::deque<ClassProbabilities> recent_;  // oldest first
};

// One recognition window.
struct WindowScores {
  double time_s = 0;          // time of the window's last frame
  bool person_found = false;  // false: no person in the window (probabilities all null)
  std::array<double, kClassCount> probabilities{};  // averaged (RecognizerConfig::average_windows)
  std::array<double, kClassCount> window_probabilities{};  // this window's alone
  int label = kClassCount - 1;                             // arg max (null when no person)
  double confidence = 0;                                   // its probability
  double distance_m = 0;  // estimated from the box (0 when no person)
  double latency_ms = 0;  // front end + model for this window
};

class StreamRecognizer {
 public:
  // The model's frames and crop size override the front end's (they must match).
  StreamRecognizer(std::shared_ptr<const GestureModel> model,
                   std::shared_ptr<PersonDetector> detector, RecognizerConfig config = {});
  // Loads the model file; the detector defaults to nothing: pass one (see make_range_detector).
  static Result<StreamRecognizer> create(const std::filesystem::path& model_file,
                                         std::shared_ptr<PersonDetector> detector,
                                         RecognizerConfig config = {});
  // Adds a frame (BGR); returns scores when a window is due.
  std::optional<WindowScores> push(const cv::Mat& bgr, double time_s);
  // The front end's settings: the configuration's, with the model's frames, crop size and flow
  // preset (front_end_for), and the configuration's flow preset if it names one.
  const FrontEndConfig& front_end_config() const { return config_.streaming.front_end; }

 private:
  std::shared_ptr<const GestureModel> model_;
  RecognizerConfig config_;
  std::unique_ptr<StreamingFrontEnd> front_end_;
  WindowAverager averager_;
};

}  // namespace digfleet::perception
