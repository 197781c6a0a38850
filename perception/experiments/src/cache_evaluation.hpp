#pragma once
// A model's test metrics on a clip cache (`digfleet preprocess` output): the paper's success
// rate, DWA, macro F1 and mAP, the confusion matrix, accuracy per class, by distance band and by
// each condition the cache's index records, and the single-clip inference time.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::experiments {

Result<nlohmann::json> evaluate_on_cache(const perception::GestureModel& model,
                                         const std::filesystem::path& cache,
                                         const perception::ClipSelection& selection);

}  // namespace digfleet::experiments
