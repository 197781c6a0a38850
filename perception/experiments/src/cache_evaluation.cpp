#include "cache_evaluation.hpp"

#include <chrono>
#include <fstream>
#include <map>

#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/metrics.hpp"

namespace digfleet::experiments {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace p = perception;

namespace {

constexpr int kBatch = 16;
constexpr int kTimedClips = 16;  // single-clip predictions timed for the inference figure

Result<std::vector<json>> read_index(const fs::path& cache) {
  std::ifstream index(cache / "index.jsonl");
  if (!index) return Error{cache.string() + ": no index.jsonl (not a clip cache)"};
  std::vector<json> entries;
  std::string line;
  int number = 0;
  while (std::getline(index, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      entries.push_back(json::parse(line));
      (void)entries.back().at("label_id").get<int>();
      if (!entries.back().value("nobody", false)) {
        (void)entries.back().at("file").get<std::string>();
      }
    } catch (const json::exception& e) {
      return Error{(cache / "index.jsonl").string() + ":" + std::to_string(number) + ": " +
                   e.what()};
    }
  }
  return entries;
}

}  // namespace

Result<CacheClassification> classify_cache(const p::GestureModel& model, const fs::path& cache,
                                           const p::ClipSelection& selection) {
  auto entries = read_index(cache);
  if (!entries) return entries.error();
  std::vector<int> labels;
  for (const json& e : *entries) labels.push_back(e["label_id"].get<int>());
  const std::vector<int> kept = p::select_clips(labels, selection);
  if (kept.empty()) return Error{cache.string() + ": no test clips selected"};

  CacheClassification out;
  std::vector<int>& truth = out.truth;
  std::vector<int>& predicted = out.predicted;
  std::vector<double>& distances = out.distances_m;
  std::vector<double>& latencies = out.latencies_ms;
  std::vector<std::vector<double>>& scores = out.scores;
  std::vector<p::ClipTensor> batch;
  auto flush = [&]() -> Status {
    if (batch.empty()) return Status::success();
    auto predictions = model.predict(batch);
    if (!predictions) return predictions.error();
    for (const p::Prediction& prediction : *predictions) {
      predicted.push_back(prediction.label);
      scores.emplace_back(prediction.probabilities.begin(), prediction.probabilities.end());
    }
    batch.clear();
    return Status::success();
  };
  for (const int i : kept) {
    const json& entry = (*entries)[static_cast<std::size_t>(i)];
    out.entries.push_back(entry);
    if (entry.value("nobody", false)) {
      // Nobody in view: the recognizer's answer is a confident null, as at run time.
      if (Status s = flush(); !s) return s.error();
      truth.push_back(entry["label_id"].get<int>());
      distances.push_back(entry.value("distance_m", 0.0));
      predicted.push_back(p::kClassCount - 1);
      std::vector<double> null_scores(p::kClassCount, 0.0);
      null_scores.back() = 1.0;
      scores.push_back(null_scores);
      continue;
    }
    auto clip = p::read_cached_clip(cache / entry["file"].get<std::string>());
    if (!clip) return clip.error();
    truth.push_back(clip->label_id);
    distances.push_back(clip->distance_m);
    if (static_cast<int>(latencies.size()) < kTimedClips) {
      const auto start = std::chrono::steady_clock::now();
      if (auto once = model.predict(clip->tensor); !once) return once.error();
      latencies.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
    batch.push_back(std::move(clip->tensor));
    if (static_cast<int>(batch.size()) == kBatch) {
      if (Status s = flush(); !s) return s.error();
    }
  }
  if (Status s = flush(); !s) return s.error();

  return out;
}

Result<json> evaluate_on_cache(const p::GestureModel& model, const fs::path& cache,
                               const p::ClipSelection& selection) {
  auto classified = classify_cache(model, cache, selection);
  if (!classified) return classified.error();
  const std::vector<int>& truth = classified->truth;
  const std::vector<int>& predicted = classified->predicted;
  const std::vector<double>& distances = classified->distances_m;
  const std::vector<double>& latencies = classified->latencies_ms;
  const std::vector<std::vector<double>>& scores = classified->scores;
  const auto confusion = p::confusion_matrix(truth, predicted, p::kClassCount);
  json per_class = json::array();
  for (int c = 0; c < p::kClassCount; ++c) {
    int total = 0;
    for (const int n : confusion[c]) total += n;
    per_class.push_back(total > 0 ? json(double(confusion[c][c]) / total) : json(nullptr));
  }
  json by_distance = json::array();
  for (const auto& band : p::accuracy_by_distance(truth, predicted, distances)) {
    by_distance.push_back({{"min", band.min_m},
                           {"max", band.max_m},
                           {"clips", band.clips},
                           {"accuracy", band.accuracy}});
  }
  double latency = 0;
  for (const double ms : latencies) latency += ms;
  json out = {{"accuracy", p::success_rate(truth, predicted)},
              {"dwa", p::distance_weighted_accuracy(truth, predicted, distances)},
              {"f1_macro", p::macro_f1(confusion)},
              {"map", p::mean_average_precision(scores, truth, p::kClassCount)},
              {"clips", truth.size()},
              {"confusion", confusion},
              {"per_class_accuracy", per_class},
              {"by_distance", by_distance},
              {"inference_ms", latency / double(latencies.size())},
              {"parameters", model.parameter_count()}};
  for (const char* key : {"lighting", "clutter", "degradation", "sensor"}) {
    std::map<std::string, std::pair<int, int>> groups;  // value -> (clips, right)
    for (std::size_t k = 0; k < classified->entries.size(); ++k) {
      const json& entry = classified->entries[k];
      if (!entry.contains(key) || !entry[key].is_string()) continue;
      auto& g = groups[entry[key].get<std::string>()];
      ++g.first;
      g.second += truth[k] == predicted[k] ? 1 : 0;
    }
    json table = json::object();
    for (const auto& [value, g] : groups) {
      table[value] = {{"clips", g.first}, {"accuracy", double(g.second) / g.first}};
    }
    out[std::string("by_") + key] = table;
  }
  return out;
}

}  // namespace digfleet::experiments
