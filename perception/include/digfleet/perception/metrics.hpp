#pragma once
// The paper's evaluation metrics (section 3.4), as pure functions over labels and scores.

#include <array>
#include <vector>

namespace digfleet::perception {

// Fraction of predictions equal to the truth (the paper's success rate), in [0, 1].
double success_rate(const std::vector<int>& truth, const std::vector<int>& predicted);

struct DwaConfig {
  double beta = 1.6;        // weight growth towards far distances
  double rho_min_m = 2.0;   // w = 1 at rho_min
  double rho_max_m = 30.0;  // w = 1 + beta at rho_max (larger beyond it)
};

// The DWA weight w = 1 + beta (rho - rho_min) / (rho_max - rho_min).
double dwa_weight(double distance_m, const DwaConfig& config = {});

// Distance-weighted accuracy. The paper prints sum(I w) / K, which exceeds 1 when most far clips
// are right (w is up to 1 + beta); we normalize by the weights, sum(I w) / sum(w), so DWA is in
// [0, 1], equals the success rate when every distance is the same, and weighs far clips more.
double distance_weighted_accuracy(const std::vector<int>& truth, const std::vector<int>& predicted,
                                  const std::vector<double>& distances_m,
                                  const DwaConfig& config = {});

// Gesture stability score: for each video, the fraction of its sliding windows (n frames each)
// whose prediction equals the video's label, averaged over videos. The paper divides the count
// by the frames n_i rather than the n_i - n + 1 windows, which caps a perfect score below 1; we
// divide by the windows, so a perfectly stable recognizer scores 1.
double gesture_stability_score(const std::vector<std::vector<int>>& window_predictions,
                               const std::vector<int>& truth);

// Row: truth, column: prediction.
using ConfusionMatrix = std::vector<std::vector<int>>;
ConfusionMatrix confusion_matrix(const std::vector<int>& truth, const std::vector<int>& predicted,
                                 int classes);

// Macro-averaged F1 over the classes that occur in the truth or the predictions.
double macro_f1(const ConfusionMatrix& confusion);

// Mean over classes (with at least one positive) of the average precision of ranking all clips
// by that class's score: AP = mean over positives of the precision at their rank.
double mean_average_precision(const std::vector<std::vector<double>>& scores,
                              const std::vector<int>& truth, int classes);

struct DistanceBand {
  double min_m = 0;
  double max_m = 0;  // the band is [min, max)
  int clips = 0;
  double accuracy = 0;  // 0 for an empty band
};
// Accuracy in 5 m bands to 30 m (the paper's range) and 10 m bands beyond, up to the farthest
// clip. Pure.
std::vector<DistanceBand> accuracy_by_distance(const std::vector<int>& truth,
                                               const std::vector<int>& predicted,
                                               const std::vector<double>& distances_m);

}  // namespace digfleet::perception
