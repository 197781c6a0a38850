// digfleet preprocess: a dataset's clips to cached clip tensors for training.

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "detector_choice.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "flow_option.hpp"
#include "progress.hpp"

namespace digfleet::app {
namespace {

struct PreprocessArguments {
  perception::CacheOptions options;
  std::string data, out;
  std::string boxes = "truth";
  DetectorChoice detector;  // for --boxes range, cnn, hog or dnn
  bool quiet = false;
  bool per_frame_boxes = false;
};

int run_preprocess(PreprocessArguments& a) {
  perception::CacheOptions& o = a.options;
  o.data = a.data;
  o.out = a.out;
  o.front_end.steady_boxes = !a.per_frame_boxes;
  if (a.boxes == "truth") {
    o.boxes = perception::BoxSource::kTruth;
  } else if (a.boxes == "range" || a.boxes == "cnn" || a.boxes == "hog" || a.boxes == "dnn") {
    o.boxes = perception::BoxSource::kDetector;
    o.detector_name = a.boxes;
    // One detector per thread; the first is made here so that a bad model file fails at once.
    DetectorChoice choice = a.detector;
    choice.name = a.boxes;
    choice.dnn_flags = "--model/--config";  // preprocess's own names for the dnn files
    auto factory = [choice] { return make_detector(choice, "--boxes"); };
    auto first = factory();
    if (!first) {
      std::cerr << "digfleet preprocess: " << first.error().message << '\n';
      return 1;
    }
    o.detector_factory = factory;
    o.detector_setup = detector_setup(choice);
  } else {
    std::cerr << "digfleet preprocess: --boxes: unknown value '" << a.boxes
              << "' (truth, range, cnn, hog or dnn)\n";
    return 2;
  }
  auto summary = perception::build_cache(o, ProgressPrinter("preprocess", a.quiet));
  if (!summary) {
    std::cerr << "digfleet preprocess: " << summary.error().message << '\n';
    return 1;
  }
  if (!a.quiet) {
    if (summary->nobody > 0) {
      std::printf("preprocess: %d clips with nobody in view (indexed, no tensor)\n",
                  summary->nobody);
    }
    if (summary->discarded > 0) {
      std::printf(
          "preprocess: %d cached clips came from another manifest, front end or detector: redone\n",
          summary->discarded);
    }
    std::printf("preprocess: %d clips (%d written, %d reused), %.1f MB, %.1f s\n", summary->clips,
                summary->written, summary->reused, summary->bytes / 1e6, summary->seconds);
  }
  return 0;
}

}  // namespace

Action add_preprocess_command(CLI::App& app) {
  auto args = std::make_shared<PreprocessArguments>();
  CLI::App* cmd = app.add_subcommand(
      "preprocess", "Turn a dataset into cached clip tensors for training (resumable)");
  cmd->add_option("--data", args->data, "Dataset folder with manifest.jsonl")->required();
  cmd->add_option("--out", args->out, "Cache folder (default DATA/cache)");
  cmd->add_option("--boxes", args->boxes,
                  "Person boxes: truth (the generator's), or a detector: range, cnn, hog or dnn")
      ->capture_default_str();
  add_range_and_cnn_options(cmd, args->detector);
  cmd->add_option("--model", args->detector.dnn_model, "dnn: .weights or .onnx file")
      ->capture_default_str();
  cmd->add_option("--config", args->detector.dnn_config, "dnn: Darknet .cfg file")
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "Clips processed in parallel")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--frames", args->options.front_end.selection.frames,
                  "r: representative frames per clip")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-weight", args->options.front_end.selection.time_weight,
                  "Frame selection: weight of a frame's position in time beside its appearance "
                  "(0: appearance alone; larger: clusters of consecutive frames spread over the "
                  "window)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--size", args->options.front_end.tensor.crop.size_px, "S: crop size in pixels")
      ->capture_default_str()
      ->check(CLI::Range(16, 512));
  cmd->add_option(
         "--candidate-tracks", args->options.front_end.search.acquisition.candidate_tracks,
         "Detections of a window's first whole-frame search each followed through its "
         "frames before the track with the best mean score is kept (1: the best detection)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->add_flag("--per-frame-boxes", args->per_frame_boxes,
                "Crop at each frame's box as detected or given (the boxes are steadied otherwise)");
  cmd->add_option("--window-start", args->options.window_start,
                  "Cache the sub-window of each clip that starts at this frame (a training view)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--window-frames", args->options.window_frames,
                  "Frames of that sub-window (0: to the clip's end)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-clips", args->options.max_clips,
                  "Only the manifest's first N clips (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  add_flow_preset_option(cmd, args->options.front_end.tensor.flow_preset);
  add_camera_motion_flag(cmd, args->options.front_end.camera_motion.compensate);
  cmd->add_flag("--poses", args->options.poses,
                "Map the dataset's ground-truth poses (DATA/poses.f32) into the crops, for pose "
                "supervision in training");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  return [args] { return run_preprocess(*args); };
}

}  // namespace digfleet::app
