#include "digfleet/perception/paired_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace digfleet::perception {

double mcnemar_exact_p(int only_a_right, int only_b_right) {
  const int n = only_a_right + only_b_right;
  if (n == 0) return 1.0;
  const int k = std::min(only_a_right, only_b_right);
  // P(X <= k) for X ~ Binomial(n, 1/2), summed in log space so that n in the thousands is exact
  // to double precision.
  double tail = 0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

PairedComparison compare_paired(const std::vector<bool>& right_a, const std::vector<bool>& right_b,
                                const std::vector<int>& cluster) {
  PairedComparison out;
  out.clips = static_cast<int>(right_a.size());
  if (out.clips == 0) return out;
  struct Sums {
    int clips = 0, right_a = 0, right_b = 0;
  };
  std::map<int, Sums> by_cluster;
  for (int i = 0; i < out.clips; ++i) {
    const bool a = right_a[i], b = right_b[i];
    out.both_right += a && b;
    out.only_a_right += a && !b;
    out.only_b_right += !a && b;
    out.both_wrong += !a && !b;
    Sums& s = by_cluster[cluster[i]];
    ++s.clips;
    s.right_a += a;
    s.right_b += b;
  }
  const double n = out.clips;
  out.accuracy_a = (out.both_right + out.only_a_right) / n;
  out.accuracy_b = (out.both_right + out.only_b_right) / n;
  out.difference = out.accuracy_b - out.accuracy_a;
  out.mcnemar_p = mcnemar_exact_p(out.only_a_right, out.only_b_right);

  // Per-clip differences d are +1 (only b), -1 (only a) or 0, so their squared deviations from
  // the mean add up from the counts.
  if (out.clips > 1) {
    const double d = out.difference;
    const double squares = out.only_b_right * (1 - d) * (1 - d) +
                           out.only_a_right * (-1 - d) * (-1 - d) +
                           (out.both_right + out.both_wrong) * d * d;
    out.standard_error_independent = std::sqrt(squares / (n - 1) / n);
  }
  const double groups = static_cast<double>(by_cluster.size());
  double cluster_squares = 0;
  for (const auto& [id, s] : by_cluster) {
    const double centred = (s.right_b - s.right_a) - s.clips * out.difference;
    cluster_squares += centred * centred;
    out.clusters.push_back({id, s.clips, static_cast<double>(s.right_a) / s.clips,
                            static_cast<double>(s.right_b) / s.clips});
  }
  if (groups > 1)
    out.standard_error_clustered = std::sqrt(groups / (groups - 1) * cluster_squares) / n;
  return out;
}

}  // namespace digfleet::perception
