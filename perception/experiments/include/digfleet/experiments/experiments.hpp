#pragma once
// The paper's experiments, regenerated on our generated data by one resumable runner: the
// comparison with the baselines, the ablations, accuracy against distance, against the number of
// training clips and against the window length n, few-shot fine-tuning from 8 gestures to 13, and
// the robustness tables by condition level. Every run shares one training budget; each writes its
// model and its test metrics under OUT/runs/NAME/, and a run whose metrics exist is not redone.
// The tables (Markdown), plots (PNG) and OUT/results.json are rewritten from the runs at the end.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::experiments {

struct ExperimentsConfig {
  // Dataset folders made by `digfleet synth` (manifest.jsonl and the videos).
  std::filesystem::path train_data = "data/train";
  std::filesystem::path val_data = "data/val";
  std::filesystem::path test_data = "data/test";
  std::filesystem::path out;
  // Where the caches and the staged datasets they are made from go (empty: `out`). Output folders
  // that share one make each cache once: runs of several configurations on the same data.
  std::filesystem::path cache_dir;
  perception::TrainConfig training;  // the budget every run shares (epochs, batch, schedule)
  int train_clips = 0;               // training clips of each run (0: all) but the learning curve
  int val_clips = 0;                 // validation clips (0: all)
  int test_clips = 0;                // test clips (0: all)
  std::vector<std::string> architectures = {"dignet", "i3d", "x3d", "timesformer", "frame-cnn"};
  // The paper's ablations; "without-flow" (flow channels zeroed) and "without-augmentation" (the
  // training clips as cached) are ours, not in the default list.
  std::vector<std::string> ablations = {"without-dada", "without-stg", "without-transformer",
                                        "cross-entropy", "short-window"};
  int short_window_frames = 4;  // the "short sequences" ablation
  // The ablation table again with each of these training seeds (full DiG-Net and every ablation,
  // runs named NAME-seedS); the table then gives each row's mean and spread over the seeds.
  std::vector<std::uint64_t> repeat_seeds;
  std::vector<int> training_sizes = {100, 250, 500, 1000};
  int subsets = 10;                                            // random subsets per training size
  std::vector<int> window_lengths = {1, 2, 4, 8, 16, 32, 84};  // n, frames the model sees
  int window_train_clips = 0;                   // training clips of those runs (0: train_clips)
  int base_classes = 8;                         // few-shot: gestures 0..7 first, then all 13
  std::vector<int> shots = {1, 5, 10, 15, 30};  // clips per new gesture
  double finetune_learning_rate_scale = 0.3;    // of training.learning_rate
  int finetune_epochs = 30;                     // few clips: more epochs, few steps each
  // Test crops: through this detector file (.pt or .yml), as at run time, or (empty) at the
  // generator's boxes made steady. Training crops always use the generator's boxes.
  std::filesystem::path test_detector;
  // GSS of the comparison runs: windows of this many frames every `gss_stride_frames` along each
  // test clip (digfleet eval's defaults; 0: no GSS).
  int gss_window_frames = 63;
  int gss_stride_frames = 7;
  int threads = 2;  // preprocessing and evaluation threads (training uses training.threads)
};

// Reads an experiments configuration (JSON; every key optional, "training" a training
// configuration). An unknown key or a bad value is an error naming the file and key.
Result<ExperimentsConfig> load_experiments_config(const std::filesystem::path& file);

struct ExperimentsProgress {
  std::string stage;  // "cache", "train", "eval", "tables"
  std::string run;    // the run or cache concerned
  int run_index = 0;  // 1-based
  int runs = 0;
  int done = 0;  // within the stage (clips, or batches of the current epoch)
  int total = 0;
  int epoch = 0;
  int epochs = 0;
};

struct ExperimentsSummary {
  int runs = 0;
  int trained = 0;  // by this call
  int reused = 0;   // finished by an earlier call
  double seconds = 0;
  std::vector<std::filesystem::path> tables;  // the Markdown tables, plots and results.json
};

// Few-shot fine-tuning clips: `shots` of each new gesture (ids base_classes..12) and
// `base_shots` of each base gesture (a balanced replay, so the base gestures are not forgotten).
perception::ClipSelection few_shot_selection(int base_classes, int shots, int base_shots);

Result<ExperimentsSummary> run_experiments(
    const ExperimentsConfig& config,
    const std::function<void(const ExperimentsProgress&)>& progress = {});

}  // namespace digfleet::experiments
