// digfleet train: DiG-Net on cached clip tensors (digfleet preprocess), with a model card.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "digfleet/experiments/experiments.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct TrainArguments {
  std::vector<std::string> data, val;
  std::string out;
  std::string config;
  bool resume = false;
  std::string init;          // fine-tune from this model file
  std::string pose_network;  // the pose route's stage 1, read from this file
  int epochs = 0;            // 0: from the configuration
  int threads = 0;           // 0: from the configuration
  long long seed = -1;
  std::string loss;
  bool no_dada = false, no_stg = false, no_transformer = false;
  bool quiet = false;
  std::string command_line;
  // digfleet finetune: few-shot fine-tuning from --init to all 13 gestures.
  bool few_shot = false;
  int shots = 0;             // clips of each new gesture
  int base_classes = 8;      // gestures 0..base_classes-1 are the base model's
  int base_shots = -1;       // clips of each base gesture (-1: as many as --shots)
  double learning_rate = 0;  // 0: from the configuration
};

// A dataset folder holds its cache in cache/; a cache folder holds index.jsonl.
Result<fs::path> cache_folder(const std::string& folder, const std::string& flag) {
  if (fs::exists(fs::path(folder) / "index.jsonl")) return fs::path(folder);
  if (fs::exists(fs::path(folder) / "cache" / "index.jsonl")) return fs::path(folder) / "cache";
  return Error{flag + " " + folder +
               ": no clip cache (index.jsonl) here or in cache/; run digfleet preprocess --data " +
               folder + " first"};
}

// What the model card says the network is.
std::string architecture_description(const std::string& architecture) {
  if (architecture == "dignet")
    return "DiG-Net (DADA + STG + Graph Transformer, cosine prototypes)";
  if (architecture == "pose-route") {
    return "pose route (a U-Net pose network on each frame, a temporal network on the keypoints' "
           "trajectories, cosine prototypes)";
  }
  return architecture + " baseline (cosine prototypes)";
}

// The command line as the model card records it.
void record_command_line(const std::shared_ptr<TrainArguments>& args, CLI::App* cmd) {
  cmd->final_callback([args, cmd] {
    args->command_line = "digfleet " + cmd->get_name();
    for (const auto& o : cmd->get_options()) {
      if (o->count() == 0 || o->get_name() == "--help") continue;
      args->command_line += " " + o->get_name();
      for (const auto& r : o->results()) {
        if (o->get_expected_min() > 0) args->command_line += " " + r;
      }
    }
  });
}

int run_train(TrainArguments& a) {
  const char* who = a.few_shot ? "digfleet finetune" : "digfleet train";
  perception::TrainConfig config;
  if (!a.config.empty()) {
    auto loaded = perception::load_train_config(a.config);
    if (!loaded) {
      std::cerr << who << ": --config " << loaded.error().message << '\n';
      return 2;
    }
    config = *loaded;
  }
  const bool pose_route = config.model.architecture == "pose-route";
  if (pose_route && (a.epochs > 0 || !a.loss.empty() || !a.init.empty())) {
    std::cerr << who << ": "
              << (a.epochs > 0      ? "--epochs"
                  : !a.loss.empty() ? "--loss"
                                    : "--init")
              << " does not apply to the pose route (its stages' epochs are pose_route."
                 "pose_epochs and pose_route.temporal_epochs in --config; --pose-network reads "
                 "stage 1 from a file)\n";
    return 2;
  }
  if (!pose_route && !a.pose_network.empty()) {
    std::cerr << who
              << ": --pose-network needs a pose route (model.architecture \"pose-route\" "
                 "in --config)\n";
    return 2;
  }
  if (a.epochs > 0) config.epochs = a.epochs;
  if (a.threads > 0) config.threads = a.threads;
  if (a.seed >= 0) config.seed = static_cast<std::uint64_t>(a.seed);
  if (!a.loss.empty()) {
    if (a.loss != "rstdal" && a.loss != "cross-entropy") {
      std::cerr << who << ": --loss: unknown value '" << a.loss << "' (rstdal or cross-entropy)\n";
      return 2;
    }
    config.loss = a.loss;
  }
  if (a.learning_rate > 0) config.learning_rate = a.learning_rate;
  if (a.no_dada) config.model.use_dada = false;
  if (a.no_stg) config.model.use_stg = false;
  if (a.no_transformer) config.model.use_transformer = false;

  perception::TrainRun run;
  for (const auto& [folders, flag, target] :
       {std::tuple{&a.data, "--data", &run.train_caches}, {&a.val, "--val", &run.val_caches}}) {
    for (const std::string& folder : *folders) {
      auto cache = cache_folder(folder, flag);
      if (!cache) {
        std::cerr << who << ": " << cache.error().message << '\n';
        return 2;
      }
      target->push_back(*cache);
    }
  }
  run.out = a.out;
  run.resume = a.resume;
  run.init = a.init;
  run.pose_network = a.pose_network;
  if (a.few_shot) {
    if (a.shots < 1 || a.base_classes < 1 || a.base_classes >= perception::kClassCount) {
      std::cerr << "digfleet finetune: --shots must be at least 1 and --base-classes in 1..12\n";
      return 2;
    }
    run.train_selection = experiments::few_shot_selection(
        a.base_classes, a.shots, a.base_shots >= 0 ? a.base_shots : a.shots);
    // The base model's card is the starting point of the configuration: same architecture.
    if (a.config.empty()) {
      auto base = perception::GestureModel::load(a.init);
      if (!base) {
        std::cerr << "digfleet finetune: --init " << base.error().message << '\n';
        return 2;
      }
      config.model = base->config();
    }
  }
  const bool terminal = isatty(fileno(stderr)) != 0;
  if (!a.quiet) {
    run.progress = [terminal](const perception::TrainProgress& p) {
      if (!terminal && p.batch != p.batches) return;
      const int width = 30;
      const int filled = p.batch * width / std::max(1, p.batches);
      std::fprintf(stderr, "%sepoch %d/%d [%s%s] %d/%d loss %.4f acc %.3f%s", terminal ? "\r" : "",
                   p.epoch, p.epochs, std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), p.batch, p.batches, p.loss, p.accuracy,
                   terminal ? "" : "\n");
    };
    run.pose_epoch_done = [terminal](const perception::PoseEpochReport& e) {
      std::fprintf(stderr,
                   "%spose network epoch %d: train error %.4f | val error %.4f crop "
                   "half-widths | %.0f s\n",
                   terminal ? "\n" : "", e.epoch, e.train_error, e.val_error, e.seconds);
    };
    run.epoch_done = [terminal, pose_route](const perception::EpochReport& e) {
      if (pose_route) {  // the temporal network's epoch: no margin
        std::fprintf(stderr,
                     "%stemporal network epoch %d: train loss %.4f acc %.3f | val loss %.4f acc "
                     "%.3f | lr %.2e | %.0f s\n",
                     terminal ? "\n" : "", e.epoch, e.train_loss, e.train_accuracy, e.val_loss,
                     e.val_accuracy, e.learning_rate, e.seconds);
        return;
      }
      std::fprintf(stderr,
                   "%sepoch %d: train loss %.4f acc %.3f | val loss %.4f acc %.3f | lr %.2e | "
                   "mu %.3f rho0 %.2f lambda %.3f | %.0f s\n",
                   terminal ? "\n" : "", e.epoch, e.train_loss, e.train_accuracy, e.val_loss,
                   e.val_accuracy, e.learning_rate, e.margin.mu, e.margin.rho0_m, e.margin.lambda,
                   e.seconds);
    };
  }
  auto report = perception::train_model(config, run);
  if (!report) {
    std::cerr << who << ": " << report.error().message << '\n';
    return 1;
  }

  // The model card beside the model: how it was trained, on what, and what it measured.
  auto model = perception::GestureModel::load(a.out);
  json epochs = json::array();
  for (const auto& e : report->epochs) {
    epochs.push_back(
        {{"epoch", e.epoch},
         {"train_loss", e.train_loss},
         {"train_accuracy", e.train_accuracy},
         {"val_loss", e.val_loss},
         {"val_accuracy", e.val_accuracy},
         {"seconds", e.seconds},
         {"margin",
          {{"mu", e.margin.mu}, {"rho0_m", e.margin.rho0_m}, {"lambda", e.margin.lambda}}}});
    if (pose_route) epochs.back().erase("margin");  // the temporal network has none
    if (e.train_pose_error > 0) epochs.back()["train_pose_error"] = e.train_pose_error;
  }
  json pose_epochs = json::array();
  for (const auto& e : report->pose_epochs) {
    pose_epochs.push_back({{"epoch", e.epoch},
                           {"train_error", e.train_error},
                           {"val_error", e.val_error},
                           {"seconds", e.seconds}});
  }
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  json card = {{"model", fs::path(a.out).filename().string()},
               {"architecture", architecture_description(config.model.architecture)},
               {"command", a.command_line},
               {"config", json::parse(perception::train_config_to_json(config))},
               {"seed", config.seed},
               {"data", {{"train", a.data}, {"val", a.val}}},
               {"train_clips", report->train_clips},
               {"val_clips", report->val_clips},
               {"parameters", model ? model->parameter_count() : 0},
               {"training_seconds", report->total_seconds},
               {"threads", config.threads},
               {"host", host},
               {"date", date},
               {"best_epoch", report->best_epoch},
               {"best_val_loss", report->best_val_loss},
               {"best_val_accuracy", report->best_val_accuracy},
               {"early_stopped", report->early_stopped},
               {"epochs", epochs}};
  if (pose_route) {
    card["pose_epochs"] = pose_epochs;
    card["keypoint_reading_seconds"] = report->keypoint_reading_seconds;
    if (!a.pose_network.empty()) card["pose_network"] = a.pose_network;
  }
  if (a.few_shot) {
    card["few_shot"] = {{"shots", a.shots},
                        {"base_classes", a.base_classes},
                        {"base_shots", a.base_shots >= 0 ? a.base_shots : a.shots}};
  }
  if (!a.init.empty()) {
    // A fine-tuning run: the card of the model it started from comes along, so the whole
    // training history (and its time) stays on record.
    card["init"] = {{"model", a.init}};
    if (std::ifstream base(fs::path(a.init).replace_extension(".json")); base) {
      try {
        json base_card = json::parse(base);
        base_card.erase("test");
        card["init"]["card"] = base_card;
      } catch (const json::exception&) {
      }
    }
  }
  const fs::path card_path = fs::path(a.out).replace_extension(".json");
  // Keep test metrics an earlier `digfleet eval --card` added.
  if (std::ifstream old(card_path); old) {
    try {
      const json previous = json::parse(old);
      if (previous.contains("test")) card["test"] = previous["test"];
    } catch (const json::exception&) {
    }
  }
  std::ofstream(card_path) << card.dump(2) << '\n';
  if (!a.quiet) {
    std::printf("train: best epoch %d (val loss %.4f, val accuracy %.4f), %d clips, %.0f s; %s\n",
                report->best_epoch, report->best_val_loss, report->best_val_accuracy,
                report->train_clips, report->total_seconds, card_path.c_str());
  }
  return 0;
}

}  // namespace

Action add_train_command(CLI::App& app) {
  auto args = std::make_shared<TrainArguments>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train DiG-Net on cached clip tensors (see preprocess); writes MODEL and MODEL.json");
  cmd->add_option("--data", args->data, "Training datasets (folders with a cache)")->required();
  cmd->add_option("--val", args->val, "Validation datasets (folders with a cache)")->required();
  cmd->add_option("--out", args->out,
                  "Model file to write (the best epoch by the configuration's keep: validation "
                  "loss by default)")
      ->required();
  cmd->add_option("--config", args->config, "Training configuration (JSON; every key optional)");
  cmd->add_flag("--resume", args->resume, "Continue from OUT.ckpt if it exists");
  cmd->add_option("--init", args->init,
                  "Fine-tune: start from this model's weights (fresh optimizer and schedule)");
  cmd->add_option("--pose-network", args->pose_network,
                  "The pose route: read its stage-1 pose network from this file (an earlier "
                  "run's OUT.pose-network.pt) instead of training it")
      ->check(CLI::ExistingFile);
  cmd->add_option("--epochs", args->epochs, "Override the configuration's epochs");
  cmd->add_option("--threads", args->threads, "Override the configuration's threads");
  cmd->add_option("--seed", args->seed, "Override the configuration's seed");
  cmd->add_option("--loss", args->loss, "rstdal or cross-entropy (ablation)");
  cmd->add_flag("--no-dada", args->no_dada, "Ablation: without the DADA blocks");
  cmd->add_flag("--no-stg", args->no_stg, "Ablation: without the spatio-temporal graph blocks");
  cmd->add_flag("--no-transformer", args->no_transformer,
                "Ablation: without the Graph Transformer");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  record_command_line(args, cmd);
  return [args] { return run_train(*args); };
}

Action add_finetune_command(CLI::App& app) {
  auto args = std::make_shared<TrainArguments>();
  args->few_shot = true;
  args->epochs = 30;
  CLI::App* cmd = app.add_subcommand(
      "finetune",
      "Few-shot fine-tuning: from a model of the first gestures to all 13 with --shots clips of "
      "each new gesture; writes MODEL and MODEL.json");
  cmd->add_option("--init", args->init, "The base model to start from")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--data", args->data, "Training datasets (folders with a cache)")->required();
  cmd->add_option("--val", args->val, "Validation datasets (folders with a cache)")->required();
  cmd->add_option("--out", args->out, "Model file to write")->required();
  cmd->add_option("--shots", args->shots, "Clips of each new gesture")->required();
  cmd->add_option("--base-classes", args->base_classes,
                  "The base model's gestures are ids 0..N-1 (default 8)");
  cmd->add_option("--base-shots", args->base_shots,
                  "Clips of each base gesture replayed (default: as many as --shots)");
  cmd->add_option("--config", args->config,
                  "Training configuration (JSON; default: the base model's architecture)");
  cmd->add_option("--epochs", args->epochs, "Epochs (default 30)");
  cmd->add_option("--learning-rate", args->learning_rate, "Peak learning rate");
  cmd->add_option("--threads", args->threads, "Override the configuration's threads");
  cmd->add_option("--seed", args->seed, "Override the configuration's seed");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  record_command_line(args, cmd);
  return [args] { return run_train(*args); };
}

}  // namespace digfleet::app
