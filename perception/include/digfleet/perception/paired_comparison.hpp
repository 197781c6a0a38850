#pragma once
// Two recognizers compared on the same clips: the paired difference of their accuracies and its
// standard error, with the clips independent and with them clustered (by performer: a clip's
// accuracy depends on its performer far more than its count says, docs/results.md).

#include <vector>

namespace digfleet::perception {

struct ClusterAccuracy {
  int cluster = 0;  // the cluster's id (a performer)
  int clips = 0;
  double accuracy_a = 0;  // in [0, 1]
  double accuracy_b = 0;
};

struct PairedComparison {
  int clips = 0;
  int both_right = 0;
  int only_a_right = 0;
  int only_b_right = 0;
  int both_wrong = 0;
  double accuracy_a = 0;  // in [0, 1]
  double accuracy_b = 0;
  double difference = 0;  // accuracy_b - accuracy_a
  // Standard error of the difference with the clips independent: the sample standard deviation
  // of the per-clip differences over sqrt(clips); 0 for fewer than two clips.
  double standard_error_independent = 0;
  // Cluster-robust (CR1) standard error: sqrt(G / (G - 1) * sum over clusters of the squared sum
  // of the cluster's centred differences) / clips, for G clusters; 0 for fewer than two clusters.
  double standard_error_clustered = 0;
  // Exact two-sided McNemar test: the binomial probability, under no difference, of a split of
  // the discordant clips at least as uneven as the one seen; 1 when no clip is discordant.
  double mcnemar_p = 1;
  std::vector<ClusterAccuracy> clusters;  // by ascending id
};

// right_a[i] and right_b[i]: whether each recognizer got clip i right; cluster[i]: its cluster.
// The three have the same length (checked by the caller). Pure.
PairedComparison compare_paired(const std::vector<bool>& right_a, const std::vector<bool>& right_b,
                                const std::vector<int>& cluster);

// The exact two-sided McNemar p-value for discordant counts b and c: min(1, 2 P(X <= min(b, c)))
// with X ~ Binomial(b + c, 1/2). Pure.
double mcnemar_exact_p(int only_a_right, int only_b_right);

}  // namespace digfleet::perception
