#include "digfleet/perception/multi_view.hpp"

#include <algorithm>
#include <cmath>

namespace digfleet::perception {

std::vector<int> view_starts(int clip_frames, const ViewConfig& config) {
  std::vector<int> starts;
  const int sub_windows = config.views - 1;
  const int span = clip_frames - config.view_frames;  // the last start
  if (sub_windows < 1 || config.view_frames < 1 || span <= 0) return starts;
  for (int i = 0; i < sub_windows; ++i) {
    const double at = sub_windows == 1 ? 0.5 * span : double(i) * span / (sub_windows - 1);
    starts.push_back(static_cast<int>(std::lround(at)));
  }
  return starts;
}

ClassProbabilities mean_probabilities(const std::vector<ClassProbabilities>& views) {
  ClassProbabilities mean{};
  if (views.empty()) return mean;
  for (const ClassProbabilities& view : views) {
    for (std::size_t c = 0; c < mean.size(); ++c) mean[c] += view[c];
  }
  for (double& p : mean) p /= double(views.size());
  return mean;
}

Prediction prediction_from(const ClassProbabilities& probabilities) {
  Prediction out;
  out.probabilities = probabilities;
  out.label = static_cast<int>(std::max_element(probabilities.begin(), probabilities.end()) -
                               probabilities.begin());
  out.confidence = probabilities[static_cast<std::size_t>(out.label)];
  return out;
}

}  // namespace digfleet::perception
