// The experiments runner end to end on a tiny configuration: every table and plot is made, a
// second call reuses every run, and bad configurations are errors naming the key.

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <tuple>

#include "digfleet/experiments/experiments.hpp"
#include "digfleet/synth/dataset.hpp"
#include "run_plan.hpp"
#include "tables.hpp"
#include "test_support.hpp"

namespace digfleet::experiments {
namespace {

namespace fs = std::filesystem;
using perception::testing_support::TempDir;

// A small clean dataset (see clean_near_dataset) in DIR/NAME.
fs::path write_dataset(const TempDir& dir, const std::string& name, int clips, std::uint64_t seed) {
  const synth::DatasetOptions o =
      perception::testing_support::clean_near_dataset(dir.path() / name, clips, seed);
  if (auto written = synth::write_dataset(o); !written) ADD_FAILURE() << written.error().message;
  return o.out;
}

ExperimentsConfig tiny_config(const TempDir& dir) {
  ExperimentsConfig c;
  c.train_data = write_dataset(dir, "train", 26, 1);
  c.val_data = write_dataset(dir, "val", 13, 2);
  c.test_data = write_dataset(dir, "test", 13, 3);
  c.out = dir.path() / "experiments";
  perception::TrainConfig& t = c.training;
  t.model.frames = 4;
  t.model.size = 32;
  t.model.stem_channels = 8;
  t.model.graph_channels = 16;
  t.model.heads = 2;
  t.model.laplacian_dims = 3;
  t.model.embedding = 16;
  t.epochs = 2;
  t.batch_size = 13;
  t.warmup_steps = 1;
  t.optimizer = "adamw";
  t.augment.enabled = false;
  t.threads = 2;
  c.short_window_frames = 2;
  c.training_sizes = {13, 26};
  c.subsets = 2;
  c.window_lengths = {1, 2, 4};
  c.shots = {1, 2};
  c.finetune_epochs = 2;
  c.gss_window_frames = 28;  // windows at frames 0, 7 and 14 of the 42-frame clips
  c.gss_stride_frames = 7;
  return c;
}

// A configuration that plans only these comparison and ablation runs (no training sizes, window
// lengths or few-shot runs).
ExperimentsConfig only_runs(std::vector<std::string> architectures,
                            std::vector<std::string> ablations) {
  ExperimentsConfig c;
  c.architectures = std::move(architectures);
  c.ablations = std::move(ablations);
  c.training_sizes = {};
  c.window_lengths = {};
  c.shots = {};
  return c;
}

TEST(Experiments, ATinyConfigurationMakesEveryTableAndPlotAndResumes) {
  TempDir dir;
  const ExperimentsConfig config = tiny_config(dir);
  int progress_calls = 0;
  const auto summary =
      run_experiments(config, [&](const ExperimentsProgress&) { ++progress_calls; });
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  // 5 architectures, 5 ablations, 2 sizes x 2 subsets, 3 window lengths, a base and 2 shots.
  EXPECT_EQ(summary->runs, 5 + 5 + 4 + 3 + 1 + 2);
  EXPECT_EQ(summary->trained, summary->runs);
  EXPECT_GT(progress_calls, summary->runs);
  const fs::path tables = config.out / "tables";
  for (const char* name :
       {"comparison.md", "distance.md", "ablation.md", "training-size.md", "window.md",
        "few-shot.md", "robustness.md", "tables.md", "accuracy-vs-distance.png",
        "accuracy-vs-training-clips.png", "accuracy-vs-window.png", "few-shot.png"}) {
    EXPECT_TRUE(fs::is_regular_file(tables / name)) << name;
    EXPECT_GT(fs::file_size(tables / name), 100U) << name;
  }
  std::ifstream results_file(config.out / "results.json");
  const auto results = nlohmann::json::parse(results_file);
  ASSERT_EQ(results.size(), static_cast<std::size_t>(summary->runs));
  for (const auto& [name, r] : results.items()) {
    EXPECT_GE(r["accuracy"].get<double>(), 0.0) << name;
    EXPECT_LE(r["accuracy"].get<double>(), 1.0) << name;
    EXPECT_GT(r["inference_ms"].get<double>(), 0.0) << name;
  }
  EXPECT_EQ(results["compare-timesformer"]["architecture"], "timesformer");
  EXPECT_EQ(results["compare-x3d"]["gss_windows"], 3);
  EXPECT_GE(results["compare-x3d"]["gss"].get<double>(), 0.0);
  EXPECT_LE(results["compare-x3d"]["gss"].get<double>(), 1.0);
  EXPECT_FALSE(results["ablation-without-stg"].contains("gss"));
  EXPECT_EQ(results["window-1"]["frames"], 1);
  EXPECT_EQ(results["size-13-2"]["train_clips"], 13);
  EXPECT_EQ(results["few-shot-base"]["train_clips"], 16);  // 2 clips of each of gestures 0..7
  EXPECT_EQ(results["few-shot-base"]["clips"], 8);         // its test: the base gestures
  EXPECT_EQ(results["few-shot-1"]["train_clips"], 13);     // one clip of every gesture
  EXPECT_EQ(results["few-shot-2"]["clips"], 13);

  std::ifstream comparison(tables / "comparison.md");
  const std::string text((std::istreambuf_iterator<char>(comparison)), {});
  for (const char* architecture :
       {"| dignet |", "| i3d |", "| x3d |", "| timesformer |", "| frame-cnn |"}) {
    EXPECT_NE(text.find(architecture), std::string::npos) << architecture;
  }

  const auto again = run_experiments(config);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->trained, 0);
  EXPECT_EQ(again->reused, summary->runs);
}

// The tiny configuration cut to one run: DiG-Net for one epoch, no GSS.
ExperimentsConfig one_dignet_run(const TempDir& dir) {
  ExperimentsConfig c = tiny_config(dir);
  c.architectures = {"dignet"};
  c.ablations = {};
  c.training_sizes = {};
  c.window_lengths = {};
  c.shots = {};
  c.gss_window_frames = 0;
  c.training.epochs = 1;
  return c;
}

TEST(Experiments, CachesAreMadeWithTheModelsFrameSelectionTimeWeight) {
  TempDir dir;
  ExperimentsConfig config = one_dignet_run(dir);
  config.training.model.selection_time_weight = 4;  // training refuses a cache made with 1
  const auto summary = run_experiments(config);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->trained, 1);
  for (const char* split : {"train-all", "val-all", "test-all"}) {
    std::ifstream record(config.out / "cache" / "n4-32px-time4" / split / "cache.json");
    ASSERT_TRUE(record) << split;
    EXPECT_EQ(nlohmann::json::parse(record).at("time_weight").get<double>(), 4.0) << split;
  }
}

TEST(Experiments, OutputFoldersSharingACacheFolderMakeEachCacheOnce) {
  TempDir dir;
  ExperimentsConfig first = one_dignet_run(dir);
  first.cache_dir = dir.path() / "shared";
  const auto made = run_experiments(first);
  ASSERT_TRUE(made.ok()) << made.error().message;
  const fs::path record = first.cache_dir / "cache" / "n4-32px" / "train-all" / "cache.json";
  ASSERT_TRUE(fs::is_regular_file(record));
  EXPECT_FALSE(fs::exists(first.out / "cache"));
  EXPECT_FALSE(fs::exists(first.out / "data"));
  const auto written = fs::last_write_time(record);

  // Another configuration (another training seed) in its own output folder trains on the same
  // caches: its run is new, the caches are not.
  ExperimentsConfig second = first;
  second.out = dir.path() / "experiments-seed2";
  second.training.seed = 2;
  const auto reused = run_experiments(second);
  ASSERT_TRUE(reused.ok()) << reused.error().message;
  EXPECT_EQ(reused->trained, 1);
  EXPECT_EQ(fs::last_write_time(record), written);
  EXPECT_FALSE(fs::exists(second.out / "cache"));
  EXPECT_TRUE(fs::is_regular_file(second.out / "runs" / "compare-dignet" / "eval.json"));
}

TEST(ExperimentsConfig, UnknownKeysArchitecturesAndAblationsAreNamed) {
  TempDir dir;
  auto write = [&](const std::string& text) {
    std::ofstream(dir.path() / "c.json") << text;
    return load_experiments_config(dir.path() / "c.json");
  };
  const std::string file = (dir.path() / "c.json").string();
  EXPECT_EQ(write(R"({"subset": 3})").error().message, file + ": unknown key 'subset'");
  EXPECT_EQ(write(R"({"architectures": ["c3d"]})").error().message,
            file + ": architectures: unknown architecture 'c3d'");
  EXPECT_NE(write(R"({"ablations": ["without-head"]})").error().message.find("unknown ablation"),
            std::string::npos);
  EXPECT_EQ(write(R"({"window_lengths": [0, 8]})").error().message,
            file + ": window_lengths: every value must be at least 1");
  EXPECT_NE(write(R"({"training": {"epochs": "many"}})").error().message.find("training"),
            std::string::npos);
  const auto good = write(
      R"({"training": {"epochs": 3}, "shots": [5], "test_clips": 100, "repeat_seeds": [2, 3]})");
  ASSERT_TRUE(good.ok()) << good.error().message;
  EXPECT_EQ(good->training.epochs, 3);
  EXPECT_EQ(good->shots, std::vector<int>{5});
  EXPECT_EQ(good->test_clips, 100);
  EXPECT_EQ(good->repeat_seeds, (std::vector<std::uint64_t>{2, 3}));
}

TEST(RunPlan, FineTuningRunsFollowTheirBaseAndShareItsArchitecture) {
  ExperimentsConfig c = only_runs({"dignet"}, {});
  c.shots = {1, 5};
  const auto runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 4U);
  EXPECT_EQ(runs[1].name, "few-shot-base");
  EXPECT_EQ(runs[2].init_run, "few-shot-base");
  EXPECT_EQ(runs[3].train.per_label_limit.at(12), 5);
  EXPECT_EQ(runs[3].train.per_label_limit.at(0), 5);
  EXPECT_EQ(runs[1].train.labels, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(RunPlan, EachAblationChangesOnlyItsOwnSwitch) {
  ExperimentsConfig c =
      only_runs({}, {"without-dada", "without-stg", "without-transformer", "cross-entropy",
                     "short-window", "without-flow", "without-augmentation"});
  c.short_window_frames = 4;
  const auto runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 7U);
  // Each switch as (dada, stg, transformer, cross-entropy, frames, flow, augmentation).
  const auto switches = [](const RunSpec& r) {
    const perception::TrainConfig& t = r.training;
    return std::tuple{t.model.use_dada,          t.model.use_stg, t.model.use_transformer,
                      t.loss == "cross-entropy", r.frames,        t.model.use_flow,
                      t.augment.enabled};
  };
  EXPECT_EQ(switches(runs[0]), std::tuple(false, true, true, false, 8, true, true));
  EXPECT_EQ(switches(runs[1]), std::tuple(true, false, true, false, 8, true, true));
  EXPECT_EQ(switches(runs[2]), std::tuple(true, true, false, false, 8, true, true));
  EXPECT_EQ(switches(runs[3]), std::tuple(true, true, true, true, 8, true, true));
  EXPECT_EQ(switches(runs[4]), std::tuple(true, true, true, false, 4, true, true));
  EXPECT_EQ(switches(runs[5]), std::tuple(true, true, true, false, 8, false, true));
  EXPECT_EQ(switches(runs[6]), std::tuple(true, true, true, false, 8, true, false));
  EXPECT_EQ(runs[6].name, "ablation-without-augmentation");
}

TEST(RunPlan, RepeatSeedsRepeatTheFullNetworkAndEveryAblationWithTheirSeeds) {
  ExperimentsConfig c = only_runs({"dignet", "i3d"}, {"without-dada", "cross-entropy"});
  c.repeat_seeds = {2, 3};
  const auto runs = plan_runs(c);
  ASSERT_EQ(runs.size(), 2U + 2U + 2U * 3U);
  std::vector<std::string> names;
  for (std::size_t i = 4; i < runs.size(); ++i) {
    names.push_back(runs[i].name);
    EXPECT_EQ(runs[i].group, "ablation-repeat");
    EXPECT_EQ(runs[i].training.seed, i < 7 ? 2U : 3U) << runs[i].name;
    EXPECT_EQ(runs[i].training.model.architecture, "dignet");
  }
  EXPECT_EQ(names, (std::vector<std::string>{"compare-dignet-seed2", "ablation-without-dada-seed2",
                                             "ablation-cross-entropy-seed2", "compare-dignet-seed3",
                                             "ablation-without-dada-seed3",
                                             "ablation-cross-entropy-seed3"}));
  EXPECT_EQ(runs[4].label, kFullDigNet);
  EXPECT_EQ(runs[6].training.loss, "cross-entropy");
  EXPECT_FALSE(runs[5].training.model.use_dada);
  EXPECT_EQ(runs[0].training.seed, 1U);  // the first seed's runs keep training.seed
}

TEST(Tables, TheAblationTableGivesEachRowsMeanAndSpreadOverTheRepeatSeeds) {
  TempDir dir;
  ExperimentsConfig c = only_runs({}, {"without-stg"});
  c.out = dir.path();
  c.repeat_seeds = {2, 3};
  const auto runs = plan_runs(c);
  const auto result = [](double accuracy) {
    return nlohmann::json{{"accuracy", accuracy}, {"dwa", 0.5}, {"f1_macro", 0.5}, {"map", 0.5}};
  };
  const std::map<std::string, nlohmann::json> results = {
      {"compare-dignet", result(0.60)},       {"ablation-without-stg", result(0.50)},
      {"compare-dignet-seed2", result(0.62)}, {"ablation-without-stg-seed2", result(0.54)},
      {"compare-dignet-seed3", result(0.64)}, {"ablation-without-stg-seed3", result(0.58)}};
  const auto written = write_tables(c, runs, results);
  ASSERT_TRUE(written.ok()) << written.error().message;
  std::ifstream file(dir.path() / "tables" / "ablation.md");
  const std::string text((std::istreambuf_iterator<char>(file)), {});
  // Means 62 and 54 %, standard deviations 2 and 4 points, mean change -8 points.
  EXPECT_NE(text.find("| full DiG-Net | 60.0 % | 0.500 | 0.500 | 0.500 | 0.0 points | 3 | 62.0 % "
                      "| 2.0 points | 0.0 points |"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("| without-stg | 50.0 % | 0.500 | 0.500 | 0.500 | -10.0 points | 3 | 54.0 % "
                      "| 4.0 points | -8.0 points |"),
            std::string::npos)
      << text;
}

std::string source_text(const std::string& relative) {
  std::ifstream in(std::string(DIGFLEET_SOURCE_DIR) + "/" + relative);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The configurations the README and `make experiments*` run: each loads, and each dataset it
// names is one the Makefile knows how to make, so a retrain from a fresh clone finds its data.
TEST(ShippedExperimentConfigurations, EachLoadsAndNamesDatasetsTheMakefileMakes) {
  const std::string makefile = source_text("Makefile");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(DIGFLEET_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const auto config = load_experiments_config(entry.path());
    ASSERT_TRUE(config.ok()) << config.error().message;
    for (const fs::path& data : {config->train_data, config->val_data, config->test_data}) {
      EXPECT_NE(makefile.find("\n" + data.string() + "/manifest.jsonl:"), std::string::npos)
          << entry.path().filename() << ": " << data;
    }
    const std::string stem = entry.path().stem().string();
    const std::string run_line = "--config experiments/" + stem + ".json";
    EXPECT_NE(makefile.find(run_line), std::string::npos) << stem << " is run by no make target";
  }
  EXPECT_GE(files, 4);
}

// The stage-1 comparisons change the shipped stage 1 (models/dignet-near-train.json) only where
// their names say: DADA's starting ray step, and on twice the clips the epochs.
TEST(ShippedExperimentConfigurations, TheStageOneRunsAreTheShippedStageOneWithTheirNamedChanges) {
  const auto shipped = perception::load_train_config(fs::path(DIGFLEET_SOURCE_DIR) /
                                                     "models/dignet-near-train.json");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  const auto training = [](const std::string& name) {
    const auto c = load_experiments_config(fs::path(DIGFLEET_SOURCE_DIR) / "experiments" / name);
    EXPECT_TRUE(c.ok()) << name;
    return c.ok() ? c->training : perception::TrainConfig{};
  };
  const auto json_of = [](const perception::TrainConfig& t) {
    return perception::train_config_to_json(t);
  };
  EXPECT_EQ(json_of(training("near-range-stage1.json")), json_of(*shipped));
  perception::TrainConfig expected = *shipped;
  expected.model.dada_ray_step = 0.125;
  EXPECT_EQ(json_of(training("near-range-stage1-ray-step.json")), json_of(expected));
  for (const int epochs : {8, 16}) {
    expected.epochs = epochs;
    expected.patience = epochs;
    const std::string name = "near-range-stage1-ray-step-x2-" + std::to_string(epochs) + "ep.json";
    EXPECT_EQ(json_of(training(name)), json_of(expected)) << name;
  }
}

// Each of the curriculum's four stage configurations in `derived` is its twin in `base` with
// `change` made to it, and nothing else.
void expect_each_stage_is(const fs::path& derived, const fs::path& base,
                          const std::function<void(perception::TrainConfig&)>& change) {
  for (const std::string stage :
       {"dignet-near-train", "dignet-train", "dignet-detector-train", "dignet-views-train"}) {
    const auto from = perception::load_train_config(base / (stage + ".json"));
    const auto to = perception::load_train_config(derived / (stage + ".json"));
    ASSERT_TRUE(from.ok()) << from.error().message;
    ASSERT_TRUE(to.ok()) << to.error().message;
    perception::TrainConfig expected = *from;
    change(expected);
    EXPECT_EQ(perception::train_config_to_json(*to), perception::train_config_to_json(expected))
        << derived / (stage + ".json");
  }
}

// The curriculum on the new stage 1 (`make dignet DIGNET_CONFIGS=experiments/curriculum-x2
// DIGNET_NEAR_TRAIN=near-train-x2`): each stage is the shipped stage with DADA's ray step starting
// at 0.125, and its stage 1 is the near-range run measured at 85.6 % (near-range-stage1-ray-step-
// x2-16ep), whose model that curriculum may start from.
TEST(ShippedExperimentConfigurations, TheCurriculumX2IsTheShippedOneStartingDadaAtAnEighth) {
  const fs::path source = DIGFLEET_SOURCE_DIR;
  expect_each_stage_is(source / "experiments/curriculum-x2", source / "models",
                       [](perception::TrainConfig& c) { c.model.dada_ray_step = 0.125; });
  const auto near_run =
      load_experiments_config(source / "experiments" / "near-range-stage1-ray-step-x2-16ep.json");
  const auto stage1 =
      perception::load_train_config(source / "experiments/curriculum-x2/dignet-near-train.json");
  ASSERT_TRUE(near_run.ok()) << near_run.error().message;
  ASSERT_TRUE(stage1.ok()) << stage1.error().message;
  EXPECT_EQ(perception::train_config_to_json(near_run->training),
            perception::train_config_to_json(*stage1));
  EXPECT_EQ(near_run->train_data, fs::path("data/near-train-x2"));
  EXPECT_NE(source_text("Makefile").find("DIGNET_NEAR_TRAIN ?= near-train\n"), std::string::npos);
}

// The wide curriculum (`make dignet DIGNET_CONFIGS=experiments/curriculum-wide
// DIGNET_NEAR_TRAIN=near-cond-train DIGNET_NEAR_VAL=near-cond-val`): each stage is curriculum-x2's
// with a wider network (stem 48, graph 128, embedding 128 channels) and nothing else changed.
TEST(ShippedExperimentConfigurations, TheWideCurriculumIsCurriculumX2WithWiderLayersOnly) {
  const fs::path source = DIGFLEET_SOURCE_DIR;
  expect_each_stage_is(source / "experiments/curriculum-wide", source / "experiments/curriculum-x2",
                       [](perception::TrainConfig& c) {
                         c.model.stem_channels = 48;
                         c.model.graph_channels = 128;
                         c.model.embedding = 128;
                       });
  const std::string makefile = source_text("Makefile");
  EXPECT_NE(makefile.find("DIGNET_NEAR_VAL ?= near-val\n"), std::string::npos);
  EXPECT_NE(makefile.find("data/near-cond-train/manifest.jsonl:"), std::string::npos);
  EXPECT_NE(makefile.find("data/near-cond-val/manifest.jsonl:"), std::string::npos);
}

}  // namespace
}  // namespace digfleet::experiments
