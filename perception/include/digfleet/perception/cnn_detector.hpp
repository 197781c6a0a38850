#pragma once
// The learned hyper-range person detector: a small fully convolutional network that predicts,
// at a quarter of the frame's resolution, a person-centre heat map, the sub-cell offset of the
// centre and the box's log width and height (the CenterNet formulation). Its 1/32 features reach
// a 2 m person 470 px tall; its 1/4 output places a 20 px person at 50 m. It is trained on the
// generator's frames and ground-truth boxes by `digfleet train-detector --backend cnn`;
// models/cnn-detector.pt ships a trained one. libtorch stays inside the library.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/detector_file.hpp"
#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception {

// Architecture: channels of the five strided stages (1/2 .. 1/32) and of the top-down pathway.
struct CnnDetectorConfig {
  std::vector<int> stage_channels = {16, 24, 48, 64, 96};
  int pyramid_channels = 32;  // lateral and top-down features
  int head_channels = 16;     // the 3x3 layer before the 1x1 heads, at 1/4
};

struct CnnDetectorOptions {
  // The frame is searched at these scales: the network is trained on people up to 0.8 of its
  // training crop (205 px), so a 2 m person (about 470 px tall) is found at a quarter scale, and
  // twice the frame's size places a person beyond 15 m (under 60 px) better (docs/results.md,
  // "Boxes fused across scales").
  std::vector<double> scales = {2.0, 1.0, 0.5, 0.25};
  // The scales a region cut around a tracked person is searched at (region_scale picks one of
  // them); empty: the whole frame's. Not 2: a small tracked person's region enlarged twice shows
  // the network an upscaled, blurred person it finds less well than at scale 1.
  std::vector<double> region_scales = {1.0, 0.5, 0.25};
  double min_score = 0.15;  // heat-map peak threshold (0..1)
  // Also search each image mirrored left to right, in the same batch, and average the two
  // outputs (heat, offsets and log sizes) before decoding: two estimates of each peak and box for
  // twice the search (docs/results.md, "The detector and its mirror image, averaged").
  bool mirror = false;
  int max_detections = 8;
  double nms_iou = 0.4;
  // The detections of one person at several scales: 0 keeps the best one's box (plain
  // non-maximum suppression); above 0, the box is the score-weighted mean of those that overlap
  // the best one at IoU of at least this (non_maximum_fusion).
  double scale_fusion_iou = 0.55;
};

// A region searched with detect_in (cut around a tracked person, a little larger than the person)
// is searched at one of the scales: the largest that makes the region's longer side at most
// kCnnRegionSide pixels, the training crop's size, or else the smallest.
constexpr int kCnnRegionSide = 256;  // pixels
double region_scale(cv::Size region, const std::vector<double>& scales);

// Loads a model file written by train_cnn_detector; a missing, foreign or truncated file is an
// error that names it.
Result<std::unique_ptr<PersonDetector>> make_cnn_detector(const std::filesystem::path& model_file,
                                                          CnnDetectorOptions options = {});
// The model loaded once; detectors made by the factory share its weights (inference only).
Result<DetectorFactory> load_cnn_detector(const std::filesystem::path& model_file,
                                          CnnDetectorOptions options = {});

struct CnnTrainingOptions {
  std::vector<std::filesystem::path> datasets;  // folders with manifest.jsonl and the clips
  std::filesystem::path out;                    // model file to write
  std::filesystem::path init;  // start from this model's weights and architecture (empty: fresh)
  CnnDetectorConfig config;    // the architecture of a fresh model
  int frames_per_clip = 8;     // spread evenly over each clip
  int steps = 1500;            // optimizer steps
  int batch_size = 16;         // crops per step
  int crop_px = 256;           // square training crops (a multiple of 32), cut around the person
  // Cells whose heat target is at least this learn the box's offset and size too, weighted by
  // the heat (1: the centre cell only, as CenterNet; 0.5: the core of each person's peak).
  double regression_min_heat = 1.0;
  // The probability that a training crop enlarges a person under 0.4 of the crop tall twice, as a
  // search at scale 2 sees them (0: never).
  double upscale_small = 0.0;
  // Hard negatives: before training, the --init model searches every training frame as at run
  // time, and its detections scoring at least hard_negative_min_score that overlap no person at
  // IoU hard_negative_max_iou are the frame's confusers; this share of the crops is then cut
  // around a random confuser (0: none, and no search). Needs `init`.
  double hard_negative_rate = 0.0;
  double hard_negative_min_score = 0.3;
  double hard_negative_max_iou = 0.3;
  double learning_rate = 2e-3;
  double min_learning_rate = 1e-5;  // the cosine schedule's floor
  int warmup_steps = 50;
  double weight_decay = 1e-4;
  int threads = 1;
  std::uint64_t seed = 1;
};

struct CnnTrainingReport {
  int frames = 0;         // training frames with a person box
  double first_loss = 0;  // mean loss of the first 50 steps
  double final_loss = 0;  // mean loss of the last 50 steps
  std::int64_t parameters = 0;
  int hard_negatives = 0;  // confusers mined in the training frames
  double seconds = 0;
};

using CnnTrainingLog = std::function<void(const std::string&)>;
Result<CnnTrainingReport> train_cnn_detector(const CnnTrainingOptions& options,
                                             const CnnTrainingLog& log = {});

}  // namespace digfleet::perception
