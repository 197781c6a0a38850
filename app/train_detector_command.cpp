// digfleet train-detector: trains a hyper-range person detector (range or cnn) on generated data.

#include <chrono>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/range_detector.hpp"

namespace digfleet::app {
namespace {

struct TrainDetectorArguments {
  std::vector<std::string> data;
  std::string out;
  std::string backend = "range";
  int frames_per_clip = 0;  // 0: the backend's default
  std::uint64_t seed = 1;
  perception::RangeTrainingOptions range;
  perception::CnnTrainingOptions cnn;
};

void log_line(const std::string& line) {
  std::cerr << "train-detector: " << line << '\n';
}

int train_range(TrainDetectorArguments& a) {
  for (const auto& d : a.data) a.range.datasets.emplace_back(d);
  if (a.frames_per_clip > 0) a.range.frames_per_clip = a.frames_per_clip;
  a.range.seed = a.seed;
  const auto started = std::chrono::steady_clock::now();
  auto model = perception::train_range_detector(a.range, log_line);
  if (!model) {
    std::cerr << "digfleet train-detector: " << model.error().message << '\n';
    return 1;
  }
  if (Status s = model->save(a.out); !s) {
    std::cerr << "digfleet train-detector: --out " << s.error().message << '\n';
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "train-detector: " << model->training_positives << " positives, "
            << model->training_negatives << " negatives, " << seconds << " s, written to " << a.out
            << '\n';
  return 0;
}

int train_cnn(TrainDetectorArguments& a) {
  for (const auto& d : a.data) a.cnn.datasets.emplace_back(d);
  if (a.frames_per_clip > 0) a.cnn.frames_per_clip = a.frames_per_clip;
  a.cnn.seed = a.seed;
  a.cnn.out = a.out;
  auto report = perception::train_cnn_detector(a.cnn, log_line);
  if (!report) {
    std::cerr << "digfleet train-detector: " << report.error().message << '\n';
    return 1;
  }
  std::cout << "train-detector: " << report->frames << " frames with a person, "
            << report->parameters << " parameters, " << report->hard_negatives
            << " hard negatives, loss " << report->first_loss << " -> " << report->final_loss
            << ", " << report->seconds << " s, written to " << a.out << '\n';
  return 0;
}

}  // namespace

Action add_train_detector_command(CLI::App& app) {
  auto args = std::make_shared<TrainDetectorArguments>();
  CLI::App* cmd = app.add_subcommand(
      "train-detector", "Train a hyper-range person detector (range or cnn) on generated data");
  cmd->add_option("--data", args->data, "Dataset folder(s) with manifest.jsonl (repeatable)")
      ->required();
  cmd->add_option("--out", args->out, "Model file to write (range: .yml, cnn: .pt)")->required();
  cmd->add_option("--backend", args->backend,
                  "range (HOG window, linear stage and re-scorer) or cnn (heat-map network)")
      ->capture_default_str()
      ->check(CLI::IsMember({"range", "cnn"}));
  cmd->add_option("--frames-per-clip", args->frames_per_clip,
                  "Frames sampled per clip (default: range 6, cnn 8)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epochs", args->range.epochs, "range: SGD epochs")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--steps", args->cnn.steps, "cnn: optimizer steps")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--batch-size", args->cnn.batch_size, "cnn: frames per step")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--learning-rate", args->cnn.learning_rate, "cnn: AdamW peak learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--regression-min-heat", args->cnn.regression_min_heat,
         "cnn: cells whose heat target is at least this learn the box too (1: centres only)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option(
         "--upscale-small", args->cnn.upscale_small,
         "cnn: probability that a crop enlarges a small person twice, as scale 2 sees them")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--hard-negatives", args->cnn.hard_negative_rate,
                  "cnn: share of crops cut around the --init model's confusers (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--hard-negative-min-score", args->cnn.hard_negative_min_score,
                  "cnn: a confuser is a detection scoring at least this that covers no person")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--init", args->cnn.init, "cnn: start from this model (its architecture too)");
  cmd->add_option("--threads", args->cnn.threads, "cnn: threads (frame decoding and libtorch)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str();
  return [args] { return args->backend == "cnn" ? train_cnn(*args) : train_range(*args); };
}

}  // namespace digfleet::app
