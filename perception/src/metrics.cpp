#include "digfleet/perception/metrics.hpp"

#include <algorithm>
#include <numeric>

namespace digfleet::perception {

double success_rate(const std::vector<int>& truth, const std::vector<int>& predicted) {
  if (truth.empty()) return 0.0;
  std::size_t correct = 0;
  for (std::size_t i = 0; i < truth.size() && i < predicted.size(); ++i) {
    correct += truth[i] == predicted[i] ? 1 : 0;
  }
  return double(correct) / double(truth.size());
}

double dwa_weight(double distance_m, const DwaConfig& c) {
  return 1.0 + c.beta * (distance_m - c.rho_min_m) / (c.rho_max_m - c.rho_min_m);
}

double distance_weighted_accuracy(const std::vector<int>& truth, const std::vector<int>& predicted,
                                  const std::vector<double>& distances_m, const DwaConfig& config) {
  double weighted = 0.0;
  double total = 0.0;
  for (std::size_t i = 0; i < truth.size() && i < predicted.size() && i < distances_m.size(); ++i) {
    const double w = dwa_weight(distances_m[i], config);
    total += w;
    if (truth[i] == predicted[i]) weighted += w;
  }
  return total > 0 ? weighted / total : 0.0;
}

double gesture_stability_score(const std::vector<std::vector<int>>& window_predictions,
                               const std::vector<int>& truth) {
  double sum = 0.0;
  int videos = 0;
  for (std::size_t i = 0; i < window_predictions.size() && i < truth.size(); ++i) {
    const auto& windows = window_predictions[i];
    if (windows.empty()) continue;
    const auto right = std::count(windows.begin(), windows.end(), truth[i]);
    sum += double(right) / double(windows.size());
    ++videos;
  }
  return videos > 0 ? sum / videos : 0.0;
}

ConfusionMatrix confusion_matrix(const std::vector<int>& truth, const std::vector<int>& predicted,
                                 int classes) {
  ConfusionMatrix m(static_cast<std::size_t>(classes), std::vector<int>(classes, 0));
  for (std::size_t i = 0; i < truth.size() && i < predicted.size(); ++i) {
    if (truth[i] < 0 || truth[i] >= classes || predicted[i] < 0 || predicted[i] >= classes)
      continue;
    ++m[truth[i]][predicted[i]];
  }
  return m;
}

double macro_f1(const ConfusionMatrix& m) {
  double sum = 0.0;
  int counted = 0;
  for (std::size_t c = 0; c < m.size(); ++c) {
    const int tp = m[c][c];
    int actual = 0, predicted = 0;
    for (std::size_t k = 0; k < m.size(); ++k) {
      actual += m[c][k];
      predicted += m[k][c];
    }
    if (actual == 0 && predicted == 0) continue;
    sum += 2.0 * tp / double(actual + predicted);  // F1 = 2 TP / (2 TP + FP + FN)
    ++counted;
  }
  return counted > 0 ? sum / counted : 0.0;
}

double mean_average_precision(const std::vector<std::vector<double>>& scores,
                              const std::vector<int>& truth, int classes) {
  double sum = 0.0;
  int counted = 0;
  std::vector<std::size_t> order(truth.size());
  for (int c = 0; c < classes; ++c) {
    const auto positives = std::count(truth.begin(), truth.end(), c);
    if (positives == 0) continue;
    std::iota(order.begin(), order.end(), 0);
    // Highest score first; ties keep the clip order so the result is deterministic.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return scores[a][static_cast<std::size_t>(c)] > scores[b][static_cast<std::size_t>(c)];
    });
    double precision_sum = 0.0;
    int hits = 0;
    for (std::size_t rank = 0; rank < order.size(); ++rank) {
      if (truth[order[rank]] == c) {
        ++hits;
        precision_sum += double(hits) / double(rank + 1);
      }
    }
    sum += precision_sum / double(positives);
    ++counted;
  }
  return counted > 0 ? sum / counted : 0.0;
}

std::vector<DistanceBand> accuracy_by_distance(const std::vector<int>& truth,
                                               const std::vector<int>& predicted,
                                               const std::vector<double>& distances_m) {
  std::vector<DistanceBand> bands;
  if (distances_m.empty()) return bands;
  const double farthest = *std::max_element(distances_m.begin(), distances_m.end());
  std::vector<double> edges = {0, 5, 10, 15, 20, 25, 30};
  while (edges.back() <= farthest) edges.push_back(edges.back() + 10);
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    DistanceBand band{edges[b], edges[b + 1], 0, 0.0};
    int right = 0;
    for (std::size_t i = 0; i < distances_m.size(); ++i) {
      if (distances_m[i] < band.min_m || distances_m[i] >= band.max_m) continue;
      ++band.clips;
      right += truth[i] == predicted[i] ? 1 : 0;
    }
    band.accuracy = band.clips > 0 ? double(right) / band.clips : 0.0;
    bands.push_back(band);
  }
  return bands;
}

}  // namespace digfleet::perception
