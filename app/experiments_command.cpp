// digfleet experiments: the paper's tables regenerated on the generated data (resumable).

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "digfleet/experiments/experiments.hpp"

namespace digfleet::app {
namespace {

struct ExperimentsArguments {
  std::string out, cache, config, train, val, test, test_detector;
  int threads = 0;
  bool quiet = false;
};

int run_experiments_command(const ExperimentsArguments& a) {
  experiments::ExperimentsConfig config;
  if (!a.config.empty()) {
    auto loaded = experiments::load_experiments_config(a.config);
    if (!loaded) {
      std::cerr << "digfleet experiments: --config " << loaded.error().message << '\n';
      return 2;
    }
    config = *loaded;
  }
  config.out = a.out;
  if (!a.cache.empty()) config.cache_dir = a.cache;
  if (!a.train.empty()) config.train_data = a.train;
  if (!a.val.empty()) config.val_data = a.val;
  if (!a.test.empty()) config.test_data = a.test;
  if (!a.test_detector.empty()) config.test_detector = a.test_detector;
  if (a.threads > 0) config.threads = a.threads;

  const bool terminal = isatty(fileno(stderr)) != 0;
  std::string last_line;
  auto progress = [&](const experiments::ExperimentsProgress& p) {
    if (a.quiet) return;
    char line[256];
    if (p.stage == "train") {
      const int width = 20;
      const int filled = p.done * width / std::max(1, p.total);
      std::snprintf(line, sizeof line, "[%d/%d] %s: epoch %d/%d [%s%s]", p.run_index, p.runs,
                    p.run.c_str(), p.epoch, p.epochs, std::string(filled, '#').c_str(),
                    std::string(width - filled, '.').c_str());
    } else if (p.stage == "cache") {
      std::snprintf(line, sizeof line, "[%d/%d] caching %s: %d/%d clips", p.run_index, p.runs,
                    p.run.c_str(), p.done, p.total);
    } else {
      std::snprintf(line, sizeof line, "[%d/%d] %s %s", p.run_index, p.runs, p.stage.c_str(),
                    p.run.c_str());
    }
    if (terminal) {
      std::fprintf(stderr, "\r%-100s", line);
    } else if (p.done == p.total || p.stage == "eval" || p.stage == "tables") {
      // A log gets a line per finished epoch, cache and evaluation.
      if (line != last_line) std::fprintf(stderr, "%s\n", line);
      last_line = line;
    }
  };
  auto summary = experiments::run_experiments(config, progress);
  if (terminal && !a.quiet) std::fprintf(stderr, "\n");
  if (!summary) {
    std::cerr << "digfleet experiments: " << summary.error().message << '\n';
    return 1;
  }
  std::printf("experiments: %d runs (%d trained now, %d from earlier), %.0f s; tables in %s\n",
              summary->runs, summary->trained, summary->reused, summary->seconds,
              (config.out / "tables").c_str());
  return 0;
}

}  // namespace

Action add_experiments_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentsArguments>();
  CLI::App* cmd = app.add_subcommand(
      "experiments",
      "The paper's experiments on generated data: baselines, ablations, accuracy against "
      "distance, training clips and window length, few-shot fine-tuning, robustness (resumable)");
  cmd->add_option("--out", args->out, "Output folder (runs, caches, tables)")->required();
  cmd->add_option("--cache", args->cache,
                  "Folder of the caches and staged datasets (default: --out); output folders "
                  "that share one make each cache once");
  cmd->add_option("--config", args->config, "Experiments configuration (JSON; keys optional)");
  cmd->add_option("--train", args->train, "Training dataset folder (default data/train)");
  cmd->add_option("--val", args->val, "Validation dataset folder (default data/val)");
  cmd->add_option("--test", args->test, "Test dataset folder (default data/test)");
  cmd->add_option("--test-detector", args->test_detector,
                  "Test crops through this detector file (.pt or .yml); default: the "
                  "generator's boxes");
  cmd->add_option("--threads", args->threads, "Preprocessing and evaluation threads");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  return [args] { return run_experiments_command(*args); };
}

}  // namespace digfleet::app
