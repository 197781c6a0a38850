#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cache_evaluation.hpp"
#include "digfleet/experiments/experiments.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/detector_file.hpp"
#include "digfleet/perception/metrics.hpp"
#include "run_plan.hpp"
#include "tables.hpp"

namespace digfleet::experiments {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace p = perception;

namespace {

using Progress = std::function<void(const ExperimentsProgress&)>;

Status write_text_atomically(const fs::path& file, const std::string& text) {
  const fs::path temporary = file.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!(out << text)) return Error{temporary.string() + ": cannot write"};
  }
  std::error_code ec;
  fs::rename(temporary, file, ec);
  if (ec) return Error{file.string() + ": cannot write: " + ec.message()};
  return Status::success();
}

// OUT/data/NAME/manifest.jsonl: the first `clips` entries of the dataset's manifest (all when 0)
// with the videos by absolute path, so that caches of a subset cost only the subset.
Result<fs::path> stage_dataset(const fs::path& data, const fs::path& folder, int clips) {
  std::ifstream in(data / "manifest.jsonl");
  if (!in)
    return Error{(data / "manifest.jsonl").string() +
                 ": no manifest (make it with digfleet synth)"};
  std::ostringstream staged;
  std::string line;
  int taken = 0, number = 0;
  while (std::getline(in, line) && (clips <= 0 || taken < clips)) {
    ++number;
    if (line.empty()) continue;
    try {
      json entry = json::parse(line);
      entry["video"] = fs::absolute(data / entry.at("video").get<std::string>()).string();
      staged << entry.dump() << '\n';
      ++taken;
    } catch (const json::exception& e) {
      return Error{(data / "manifest.jsonl").string() + ":" + std::to_string(number) + ": " +
                   e.what()};
    }
  }
  if (taken == 0) return Error{(data / "manifest.jsonl").string() + ": no clips"};
  if (clips > 0 && taken < clips) {
    return Error{(data / "manifest.jsonl").string() + ": " + std::to_string(taken) +
                 " clips, the experiments ask for " + std::to_string(clips)};
  }
  std::error_code ec;
  fs::create_directories(folder, ec);
  const fs::path manifest = folder / "manifest.jsonl";
  std::ifstream existing(manifest);
  std::stringstream before;
  before << existing.rdbuf();
  if (before.str() != staged.str()) {
    if (Status s = write_text_atomically(manifest, staged.str()); !s) return s.error();
  }
  return folder;
}

// "n8-64px" for the caches of 8-frame windows of 64 px crops; a frame selection's time weight
// other than 1 and a flow preset other than medium are named too ("n8-64px-time16-ultrafast"), so
// that runs that differ in them do not remake each other's caches.
std::string cache_folder(const p::ModelConfig& model) {
  std::ostringstream name;
  name << 'n' << model.frames << '-' << model.size << "px";
  if (model.selection_time_weight != 1.0) name << "-time" << model.selection_time_weight;
  if (model.flow_preset != p::FlowPreset::kMedium)
    name << '-' << p::flow_preset_name(model.flow_preset);
  return name.str();
}

class Runner {
 public:
  Runner(const ExperimentsConfig& config, const Progress& progress)
      : c_(config), progress_(progress) {}

  Result<ExperimentsSummary> run() {
    const auto started = std::chrono::steady_clock::now();
    if (c_.out.empty()) return Error{"--out: an output folder is required"};
    if (!c_.test_detector.empty()) {
      auto factory = p::load_detector_file(c_.test_detector);
      if (!factory) return Error{"test_detector: " + factory.error().message};
      detector_ = *factory;
    }
    const std::vector<RunSpec> runs = plan_runs(c_);
    if (runs.empty()) return Error{"the configuration asks for no runs"};
    std::error_code ec;
    fs::create_directories(c_.out / "runs", ec);
    if (ec) return Error{c_.out.string() + ": cannot create: " + ec.message()};
    ExperimentsSummary summary;
    summary.runs = static_cast<int>(runs.size());
    std::map<std::string, json> results;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      auto result = ensure_run(runs[i], static_cast<int>(i) + 1, summary.runs, summary);
      if (!result) return Error{"run " + runs[i].name + ": " + result.error().message};
      results[runs[i].name] = *result;
    }
    report({"tables", "", summary.runs, summary.runs, 0, 0, 0, 0});
    auto tables = write_tables(c_, runs, results);
    if (!tables) return tables.error();
    summary.tables = *tables;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return summary;
  }

 private:
  void report(const ExperimentsProgress& progress) const {
    if (progress_) progress_(progress);
  }

  // A cache of the dataset as the run's model sees it: its frame count, crop size, frame
  // selection's time weight and flow preset (training refuses a cache made otherwise).
  Result<fs::path> cache(const fs::path& data, const std::string& split, int clips,
                         const p::ModelConfig& model, bool through_detector, const std::string& run,
                         int index, int runs, int window_start = 0, int window_frames = 0) {
    const std::string staged_name = split + "-" + (clips > 0 ? std::to_string(clips) : "all");
    const fs::path root = c_.cache_dir.empty() ? c_.out : c_.cache_dir;
    auto staged = stage_dataset(data, root / "data" / staged_name, clips);
    if (!staged) return staged.error();
    p::CacheOptions o;
    o.data = *staged;
    o.out = root / "cache" / cache_folder(model) / staged_name;
    if (window_frames > 0) {
      o.out += "-window" + std::to_string(window_start) + "+" + std::to_string(window_frames);
      o.window_start = window_start;
      o.window_frames = window_frames;
    }
    o.front_end.selection.frames = model.frames;
    o.front_end.selection.time_weight = model.selection_time_weight;
    o.front_end.tensor.crop.size_px = model.size;
    o.front_end.tensor.flow_preset = model.flow_preset;
    o.threads = c_.threads;
    if (through_detector) {
      o.boxes = p::BoxSource::kDetector;
      o.detector_name = c_.test_detector.string();
      const p::DetectorFactory factory = detector_;
      o.detector_factory = [factory]() -> Result<std::shared_ptr<p::PersonDetector>> {
        return std::shared_ptr<p::PersonDetector>(factory());
      };
    }
    auto built = p::build_cache(o, [&](int done, int total) {
      report({"cache", run + " (" + staged_name + ", n = " + std::to_string(model.frames) + ")",
              index, runs, done, total, 0, 0});
    });
    if (!built) return built.error();
    return o.out;
  }

  Result<json> ensure_run(const RunSpec& spec, int index, int runs, ExperimentsSummary& summary) {
    const fs::path dir = c_.out / "runs" / spec.name;
    const fs::path eval_file = dir / "eval.json";
    if (std::ifstream done(eval_file); done) {
      json result;
      try {
        result = json::parse(done);
      } catch (const json::exception&) {
        // A damaged result is redone below (the model's checkpoint resumes the training).
      }
      if (result.is_object()) {
        ++summary.reused;
        if (!wants_gss(spec) || result.contains("gss")) return result;
        // A result from before GSS was measured: add it from the finished model.
        auto model = p::GestureModel::load(dir / "model.pt");
        if (!model) return model.error();
        if (Status s = add_gss(*model, spec, index, runs, result); !s) return s.error();
        if (Status s = write_text_atomically(eval_file, result.dump(2) + "\n"); !s) {
          return s.error();
        }
        return result;
      }
    }
    const p::ModelConfig& seen = spec.training.model;  // what the caches are made for
    auto train =
        cache(c_.train_data, "train", spec.train_clips, seen, false, spec.name, index, runs);
    if (!train) return train.error();
    auto val = cache(c_.val_data, "val", c_.val_clips, seen, false, spec.name, index, runs);
    if (!val) return val.error();
    auto test = cache(c_.test_data, "test", c_.test_clips, seen, detector_ != nullptr, spec.name,
                      index, runs);
    if (!test) return test.error();

    std::error_code ec;
    fs::create_directories(dir, ec);
    p::TrainRun run;
    run.train_caches = {*train};
    run.val_caches = {*val};
    run.out = dir / "model.pt";
    run.resume = true;
    run.train_selection = spec.train;
    run.val_selection = spec.val;
    if (!spec.init_run.empty()) run.init = c_.out / "runs" / spec.init_run / "model.pt";
    run.progress = [&](const p::TrainProgress& t) {
      report({"train", spec.name, index, runs, t.batch, t.batches, t.epoch, t.epochs});
    };
    auto trained = p::train_model(spec.training, run);
    if (!trained) return trained.error();
    report({"eval", spec.name, index, runs, 0, 1, 0, 0});
    auto model = p::GestureModel::load(run.out);
    if (!model) return model.error();
    p::set_inference_threads(1);  // the inference figure is single-core
    auto result = evaluate_on_cache(*model, *test, spec.test);
    p::set_inference_threads(c_.threads);
    if (!result) return result.error();
    json& r = *result;
    r["run"] = spec.name;
    r["group"] = spec.group;
    r["label"] = spec.label;
    r["architecture"] = spec.training.model.architecture;
    r["frames"] = spec.frames;
    r["train_clips"] = trained->train_clips;
    r["val_clips"] = trained->val_clips;
    r["epochs"] = trained->epochs.size();
    r["best_epoch"] = trained->best_epoch;
    r["best_val_accuracy"] = trained->best_val_accuracy;
    r["training_seconds"] = trained->total_seconds;
    r["test_boxes"] = detector_ ? c_.test_detector.string() : "generator (steady)";
    if (wants_gss(spec)) {
      if (Status s = add_gss(*model, spec, index, runs, r); !s) return s.error();
    }
    if (Status s = write_text_atomically(eval_file, r.dump(2) + "\n"); !s) return s.error();
    ++summary.trained;
    return r;
  }

  bool wants_gss(const RunSpec& spec) const {
    return spec.group == "comparison" && c_.gss_window_frames > 0;
  }

  Status add_gss(const p::GestureModel& model, const RunSpec& spec, int index, int runs,
                 json& result) {
    auto gss = stability_score(model, spec, index, runs);
    if (!gss) return gss.error();
    result["gss"] = gss->first;
    result["gss_windows"] = gss->second;
    result["gss_window_frames"] = c_.gss_window_frames;
    result["gss_stride_frames"] = c_.gss_stride_frames;
    return Status::success();
  }

  // GSS over sliding windows along each test clip (each window a cache of its own), and the
  // number of windows per clip.
  Result<std::pair<double, int>> stability_score(const p::GestureModel& model, const RunSpec& spec,
                                                 int index, int runs) {
    const int clip_frames = test_clip_frames();
    std::vector<std::vector<int>> windows;
    std::vector<int> truth;
    int count = 0;
    for (int start = 0; start + c_.gss_window_frames <= clip_frames;
         start += c_.gss_stride_frames) {
      auto cached =
          cache(c_.test_data, "test", c_.test_clips, spec.training.model, detector_ != nullptr,
                spec.name, index, runs, start, c_.gss_window_frames);
      if (!cached) return cached.error();
      auto classified = classify_cache(model, *cached, spec.test);
      if (!classified) return classified.error();
      if (windows.empty()) windows.resize(classified->predicted.size());
      for (std::size_t i = 0; i < windows.size() && i < classified->predicted.size(); ++i) {
        windows[i].push_back(classified->predicted[i]);
      }
      truth = classified->truth;
      ++count;
    }
    if (count == 0) {
      return Error{"gss_window_frames " + std::to_string(c_.gss_window_frames) +
                   " is longer than the test clips (" + std::to_string(clip_frames) + " frames)"};
    }
    return std::pair{p::gesture_stability_score(windows, truth), count};
  }

  // The frame count of the first test clip (the generator's clips are all of one length).
  int test_clip_frames() const {
    std::ifstream manifest(c_.test_data / "manifest.jsonl");
    std::string line;
    std::getline(manifest, line);
    try {
      return json::parse(line).value("frames", 0);
    } catch (const json::exception&) {
      return 0;
    }
  }

  const ExperimentsConfig& c_;
  const Progress& progress_;
  p::DetectorFactory detector_;
};

}  // namespace

Result<ExperimentsSummary> run_experiments(const ExperimentsConfig& config,
                                           const Progress& progress) {
  return Runner(config, progress).run();
}

}  // namespace digfleet::experiments
