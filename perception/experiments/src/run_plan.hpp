#pragma once
// The runs the experiments consist of, planned from the configuration (pure), and the few-shot
// clip selection `digfleet finetune` shares.

#include <string>
#include <vector>

#include "digfleet/experiments/experiments.hpp"

namespace digfleet::experiments {

struct RunSpec {
  std::string name;   // its folder under OUT/runs/
  std::string group;  // "comparison", "ablation", "training-size", "window", "few-shot"
  std::string label;  // its row in the group's table
  perception::TrainConfig training;
  int frames = 8;       // n: the cache it trains and tests on
  int train_clips = 0;  // the staged training set it draws from (0: all)
  perception::ClipSelection train, val, test;
  std::string init_run;  // fine-tuning: the run whose model it starts from
};

// The label of the ablation table's row of the whole network.
inline constexpr const char* kFullDigNet = "full DiG-Net";

// Every run, in the order they are made (a fine-tuning run after the run it starts from).
std::vector<RunSpec> plan_runs(const ExperimentsConfig& config);

}  // namespace digfleet::experiments
