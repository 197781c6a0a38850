// digfleet train-detector: trains the hyper-range person detector on generated datasets.

#include <chrono>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "digfleet/perception/range_detector.hpp"

namespace digfleet::app {
namespace {

struct TrainDetectorArguments {
  std::vector<std::string> data;
  std::string out;
  perception::RangeTrainingOptions options;
};

int run_train_detector(TrainDetectorArguments& a) {
  for (const auto& d : a.data) a.options.datasets.emplace_back(d);
  const auto started = std::chrono::steady_clock::now();
  auto model = perception::train_range_detector(
      a.options, [](const std::string& line) { std::cerr << "train-detector: " << line << '\n'; });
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

}  // namespace

Action add_train_detector_command(CLI::App& app) {
  auto args = std::make_shared<TrainDetectorArguments>();
  CLI::App* cmd = app.add_subcommand("train-detector",
                                     "Train the hyper-range person detector on generated data");
  cmd->add_option("--data", args->data, "Dataset folder(s) with manifest.jsonl (repeatable)")
      ->required();
  cmd->add_option("--out", args->out, "Model file to write (.yml)")->required();
  cmd->add_option("--frames-per-clip", args->options.frames_per_clip, "Frames sampled per clip")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epochs", args->options.epochs, "SGD epochs")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->options.seed, "Seed")->capture_default_str();
  return [args] { return run_train_detector(*args); };
}

}  // namespace digfleet::app
