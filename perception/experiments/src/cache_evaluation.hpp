#pragma once
// A model's test metrics on a clip cache (`digfleet preprocess` output): the paper's success
// rate, DWA, macro F1 and mAP, the confusion matrix, accuracy per class, by distance band and by
// each condition the cache's index records, and the single-clip inference time.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::experiments {

// Every selected clip's truth and the model's answer, in cache order.
struct CacheClassification {
  std::vector<nlohmann::json> entries;  // the clips' index lines
  std::vector<int> truth, predicted;
  std::vector<double> distances_m;
  std::vector<std::vector<double>> scores;
  std::vector<double> latencies_ms;  // single-clip predictions of the first clips
};
Result<CacheClassification> classify_cache(const perception::GestureModel& model,
                                           const std::filesystem::path& cache,
                                           const perception::ClipSelection& selection);

Result<nlohmann::json> evaluate_on_cache(const perception::GestureModel& model,
                                         const std::filesystem::path& cache,
                                         const perception::ClipSelection& selection);

}  // namespace digfleet::experiments
