#pragma once
// The person-detector flags shared by preprocess, detect-eval, eval and recognize, and the one
// place that turns them into a detector.

#include <CLI/CLI.hpp>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "digfleet/core/fnv1a.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/person_detector.hpp"
#include "digfleet/perception/range_detector.hpp"

namespace digfleet::app {

struct DetectorChoice {
  std::string name = "cnn";  // cnn or range (the hyper-range detectors), hog or dnn
  std::string range_model = DIGFLEET_DEFAULT_RANGE_MODEL;
  double min_score = 0.5;  // range: detection threshold
  std::string cnn_model = DIGFLEET_DEFAULT_CNN_MODEL;
  double cnn_min_score = 0.15;  // cnn: heat-map peak threshold
  std::vector<double> cnn_scales = perception::CnnDetectorOptions{}.scales;  // cnn: frame scales
  std::vector<double> cnn_region_scales =
      perception::CnnDetectorOptions{}.region_scales;  // cnn: a tracked region's scales
  bool cnn_mirror = false;   // cnn: also search the mirror image, average the two
  double cnn_scale_fusion =  // cnn: IoU at which a person's boxes across scales are averaged
      perception::CnnDetectorOptions{}.scale_fusion_iou;
  std::string dnn_model = DIGFLEET_DEFAULT_DETECTOR_DIR "/yolo-fastest-1.1_body.weights";
  std::string dnn_config = DIGFLEET_DEFAULT_DETECTOR_DIR "/yolo-fastest-1.1_body.cfg";
  std::string dnn_flags = "--dnn-model/--dnn-config";  // how errors name the dnn files' flags
};

// Adds the hyper-range detectors' flags: --range-model, --min-score, --cnn-model, --cnn-min-score,
// --cnn-scales, --cnn-region-scales, --cnn-mirror and --cnn-scale-fusion.
inline void add_range_and_cnn_options(CLI::App* cmd, DetectorChoice& choice) {
  cmd->add_option("--range-model", choice.range_model, "range: model file")->capture_default_str();
  cmd->add_option("--min-score", choice.min_score, "range: detection threshold (0..1)")
      ->capture_default_str();
  cmd->add_option("--cnn-model", choice.cnn_model, "cnn: model file")->capture_default_str();
  cmd->add_option("--cnn-min-score", choice.cnn_min_score, "cnn: detection threshold (0..1)")
      ->capture_default_str();
  cmd->add_option("--cnn-scales", choice.cnn_scales,
                  "cnn: scales at which a whole frame is searched, each in [0.001, 4]")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 4.0))
      ->capture_default_str();
  cmd->add_option("--cnn-region-scales", choice.cnn_region_scales,
                  "cnn: scales at which a region around a tracked person is searched, each in "
                  "[0.001, 4]")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 4.0))
      ->capture_default_str();
  cmd->add_flag("--cnn-mirror", choice.cnn_mirror,
                "cnn: also search each image mirrored left to right and average the two outputs "
                "(twice the search)");
  cmd->add_option("--cnn-scale-fusion", choice.cnn_scale_fusion,
                  "cnn: average a person's boxes from the searched scales that overlap the best "
                  "one at this IoU or more, weighted by score (0: the best box alone)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

// Adds --detector (under `flag`), the hyper-range detectors' flags, --dnn-model and --dnn-config.
inline void add_detector_options(CLI::App* cmd, DetectorChoice& choice, const std::string& flag,
                                 const std::string& help) {
  cmd->add_option(flag, choice.name, help)->capture_default_str();
  add_range_and_cnn_options(cmd, choice);
  cmd->add_option("--dnn-model", choice.dnn_model, "dnn: .weights or .onnx file")
      ->capture_default_str();
  cmd->add_option("--dnn-config", choice.dnn_config, "dnn: Darknet .cfg file")
      ->capture_default_str();
}

// What the chosen detector's boxes depend on: its model files' contents and its settings (a
// dataset cache records it, so that a cache from another model or threshold is redone). A file
// that cannot be read hashes as "unreadable"; making the detector reports it.
inline std::string detector_setup(const DetectorChoice& choice) {
  const auto file = [](const std::string& path) {
    const auto hash = fnv1a_file(path);
    return hash ? "fnv1a " + std::to_string(*hash) : std::string("unreadable");
  };
  std::ostringstream setup;
  if (choice.name == "range") {
    setup << "model " << file(choice.range_model) << ", min score " << choice.min_score;
  } else if (choice.name == "cnn") {
    setup << "model " << file(choice.cnn_model) << ", min score " << choice.cnn_min_score
          << ", scales";
    for (const double scale : choice.cnn_scales) setup << ' ' << scale;
    if (!choice.cnn_region_scales.empty()) {
      setup << ", region scales";
      for (const double scale : choice.cnn_region_scales) setup << ' ' << scale;
    }
    if (choice.cnn_mirror) setup << ", mirrored";
    if (choice.cnn_scale_fusion > 0) setup << ", scale fusion " << choice.cnn_scale_fusion;
  } else if (choice.name == "dnn") {
    setup << "weights " << file(choice.dnn_model) << ", config " << file(choice.dnn_config);
  }
  return setup.str();  // hog: built in, nothing to record
}

// The detector named by the flags; the error names the flag at fault.
inline Result<std::shared_ptr<perception::PersonDetector>> make_detector(
    const DetectorChoice& choice, const std::string& flag) {
  if (choice.name == "range") {
    perception::RangeDetectorOptions options;
    options.min_score = choice.min_score;
    auto made = perception::make_range_detector(choice.range_model, options);
    if (!made) return Error{"--range-model " + made.error().message};
    return std::shared_ptr<perception::PersonDetector>(std::move(made).value());
  }
  if (choice.name == "cnn") {
    perception::CnnDetectorOptions options;
    options.min_score = choice.cnn_min_score;
    options.scales = choice.cnn_scales;
    options.region_scales = choice.cnn_region_scales;
    options.mirror = choice.cnn_mirror;
    options.scale_fusion_iou = choice.cnn_scale_fusion;
    auto made = perception::make_cnn_detector(choice.cnn_model, options);
    if (!made) return Error{"--cnn-model " + made.error().message};
    return std::shared_ptr<perception::PersonDetector>(std::move(made).value());
  }
  if (choice.name == "hog") {
    return std::shared_ptr<perception::PersonDetector>(perception::make_hog_detector());
  }
  if (choice.name == "dnn") {
    perception::DnnDetectorOptions options;
    options.model = choice.dnn_model;
    options.config = choice.dnn_config;
    auto made = perception::make_dnn_detector(options);
    if (!made) return Error{choice.dnn_flags + ": " + made.error().message};
    return std::shared_ptr<perception::PersonDetector>(std::move(made).value());
  }
  return Error{flag + ": unknown value '" + choice.name + "' (range, cnn, hog or dnn)"};
}

}  // namespace digfleet::app
