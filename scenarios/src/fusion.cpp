#include "digfleet/scenarios/fusion.hpp"

#include <algorithm>

namespace digfleet::scenarios {

double fusion_weight(double confidence, double distance_m, const FusionSettings& settings) {
  const double r = std::max(0.0, distance_m) / settings.reference_distance_m;
  return std::max(0.0, confidence) / (1.0 + r * r);
}

FusedScores fuse_windows(const std::vector<RobotWindow>& windows, double now_s,
                         const FusionSettings& settings) {
  FusedScores out;
  out.scores.time_s = now_s;
  std::vector<const RobotWindow*> fresh;
  for (const RobotWindow& w : windows) {
    if (now_s - w.time_s <= settings.max_age_s + 1e-9) fresh.push_back(&w);
  }
  if (fresh.empty()) {
    out.scores.probabilities[interpreter::kNullGesture] = 1.0;
    return out;
  }
  double total = 0.0;
  for (const RobotWindow* w : fresh) {
    out.weights.push_back(fusion_weight(w->confidence, w->distance_m, settings));
    total += out.weights.back();
  }
  for (double& w : out.weights) w = total > 0 ? w / total : 1.0 / static_cast<double>(fresh.size());
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    out.contributors.push_back(fresh[i]->robot);
    for (std::size_t c = 0; c < out.scores.probabilities.size(); ++c) {
      out.scores.probabilities[c] += out.weights[i] * fresh[i]->probabilities[c];
    }
  }
  return out;
}

}  // namespace digfleet::scenarios
