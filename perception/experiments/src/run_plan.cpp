#include "run_plan.hpp"

#include <algorithm>

namespace digfleet::experiments {
namespace p = perception;

p::ClipSelection few_shot_selection(int base_classes, int shots, int base_shots) {
  p::ClipSelection s;
  for (int label = 0; label < p::kClassCount; ++label) {
    s.per_label_limit[label] = label < base_classes ? base_shots : shots;
  }
  return s;
}

std::vector<RunSpec> plan_runs(const ExperimentsConfig& c) {
  std::vector<RunSpec> runs;
  RunSpec base;
  base.training = c.training;
  base.frames = c.training.model.frames;
  base.train_clips = c.train_clips;
  base.train.max_clips = c.train_clips;
  base.val.max_clips = c.val_clips;
  base.test.max_clips = c.test_clips;
  auto add = [&](RunSpec spec) { runs.push_back(std::move(spec)); };

  for (const std::string& architecture : c.architectures) {
    RunSpec r = base;
    r.name = "compare-" + architecture;
    r.group = "comparison";
    r.label = architecture;
    r.training.model.architecture = architecture;
    add(r);
  }
  const auto ablated = [&](const std::string& ablation) {
    RunSpec r = base;
    r.name = "ablation-" + ablation;
    r.group = "ablation";
    r.label = ablation;
    r.training.model.architecture = "dignet";
    if (ablation == "without-dada") r.training.model.use_dada = false;
    if (ablation == "without-stg") r.training.model.use_stg = false;
    if (ablation == "without-transformer") r.training.model.use_transformer = false;
    if (ablation == "cross-entropy") r.training.loss = "cross-entropy";
    if (ablation == "without-flow") r.training.model.use_flow = false;
    if (ablation == "without-augmentation") r.training.augment.enabled = false;
    if (ablation == "short-window") r.frames = r.training.model.frames = c.short_window_frames;
    return r;
  };
  for (const std::string& ablation : c.ablations) add(ablated(ablation));
  // The ablation table's repeats: full DiG-Net (as its comparison run) and every ablation again.
  for (const std::uint64_t seed : c.repeat_seeds) {
    const std::string suffix = "-seed" + std::to_string(seed);
    RunSpec full = base;
    full.name = "compare-dignet";
    full.label = kFullDigNet;
    full.training.model.architecture = "dignet";
    std::vector<RunSpec> repeats = {full};
    for (const std::string& ablation : c.ablations) repeats.push_back(ablated(ablation));
    for (RunSpec& r : repeats) {
      r.name += suffix;
      r.group = "ablation-repeat";
      r.training.seed = seed;
      add(r);
    }
  }
  for (const int size : c.training_sizes) {
    for (int subset = 0; subset < c.subsets; ++subset) {
      RunSpec r = base;
      r.name = "size-" + std::to_string(size) + "-" + std::to_string(subset + 1);
      r.group = "training-size";
      r.label = std::to_string(size);
      r.training.model.architecture = "dignet";
      r.train_clips = std::max(c.train_clips, size);
      r.train.max_clips = size;
      r.train.seed = 1000 + static_cast<std::uint64_t>(subset);
      add(r);
    }
  }
  for (const int n : c.window_lengths) {
    RunSpec r = base;
    r.name = "window-" + std::to_string(n);
    r.group = "window";
    r.label = std::to_string(n);
    r.training.model.architecture = "dignet";
    r.frames = r.training.model.frames = n;
    if (c.window_train_clips > 0) r.train_clips = r.train.max_clips = c.window_train_clips;
    add(r);
  }
  if (!c.shots.empty()) {
    RunSpec b = base;
    b.name = "few-shot-base";
    b.group = "few-shot";
    b.label = "base";
    b.training.model.architecture = "dignet";
    for (int label = 0; label < c.base_classes; ++label) b.train.labels.push_back(label);
    b.val.labels = b.train.labels;
    b.test.labels = b.train.labels;  // its row reports the base gestures it learned
    if (c.train_clips > 0) b.train.max_clips = c.train_clips * c.base_classes / p::kClassCount;
    add(b);
    for (const int shots : c.shots) {
      RunSpec r = base;
      r.name = "few-shot-" + std::to_string(shots);
      r.group = "few-shot";
      r.label = std::to_string(shots);
      r.training.model.architecture = "dignet";
      r.training.learning_rate *= c.finetune_learning_rate_scale;
      r.training.epochs = c.finetune_epochs;
      r.training.warmup_steps = std::min(r.training.warmup_steps, 10);
      r.training.margin_warmup_epochs = 0;
      r.train = few_shot_selection(c.base_classes, shots, shots);
      r.init_run = b.name;
      add(r);
    }
  }
  return runs;
}

}  // namespace digfleet::experiments
