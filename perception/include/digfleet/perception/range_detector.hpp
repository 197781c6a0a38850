#pragma once
// The hyper-range person detector: a small learned model made for people 20 to 480 px tall.
// A 12x32 HOG window (4 px cells) over an image pyramid that starts above the native resolution,
// a linear SVM trained on the generator's frames and ground-truth boxes (with one round of hard
// negatives), and a ridge regression from the window's features to the box, so that a box drawn
// around a person with raised or pointing arms still fits. `digfleet train-detector` trains it;
// models/range-detector.yml ships a trained one.

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception {

struct RangeDetectorModel {
  static constexpr int kWindowWidth = 12, kWindowHeight = 32;  // pixels
  std::vector<float> weights;  // HOG descriptor weights; the SVM bias follows as the last value
  cv::Mat box_regression;      // (descriptor + 1) x 4: window -> (dx, dy, log dw, log dh)
  // Second stage: a one-hidden-layer network that re-scores the linear stage's candidates.
  cv::Mat rescorer_hidden;      // hidden x (descriptor + 1), ReLU
  cv::Mat rescorer_output;      // 1 x (hidden + 1), logistic
  double window_margin = 1.15;  // the window is this much taller than the person
  int training_positives = 0, training_negatives = 0;

  Status save(const std::filesystem::path& file) const;
  static Result<RangeDetectorModel> load(const std::filesystem::path& file);
};

struct RangeDetectorOptions {
  double upscale = 1.6;          // first pyramid level relative to the frame (finds ~20 px people)
  double scale_step = 1.12;      // between pyramid levels
  double candidate_score = 0.3;  // the linear stage's threshold (logistic of its margin)
  int max_candidates = 60;       // re-scored by the second stage
  double min_score = 0.5;        // the second stage's threshold
  int max_detections = 8;
  double nms_iou = 0.3;
};

Result<std::unique_ptr<PersonDetector>> make_range_detector(const std::filesystem::path& model_file,
                                                            RangeDetectorOptions options = {});
std::unique_ptr<PersonDetector> make_range_detector(RangeDetectorModel model,
                                                    RangeDetectorOptions options = {});

struct RangeTrainingOptions {
  std::vector<std::filesystem::path> datasets;  // folders with manifest.jsonl and the clips
  int frames_per_clip = 6;
  int negatives_per_frame = 12;
  int jittered_positives = 3;  // shifted and scaled copies of each positive (for the regression)
  int epochs = 12;
  int rescorer_hidden = 48;
  int rescorer_epochs = 15;
  double regularization = 1e-4;
  int hard_negative_frames = 200;
  std::uint64_t seed = 1;
};

using TrainingLog = std::function<void(const std::string&)>;
Result<RangeDetectorModel> train_range_detector(const RangeTrainingOptions& options,
                                                const TrainingLog& log = {});

}  // namespace digfleet::perception
