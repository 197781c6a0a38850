#include "digfleet/perception/paired_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace digfleet::perception {
namespace {

// Clip:      0  1  2  3  4  5
// a right:   1  1  0  0  1  0
// b right:   1  0  1  1  1  0
// cluster:   7  7  7  3  3  3
PairedComparison six_clips() {
  return compare_paired({true, true, false, false, true, false},
                        {true, false, true, true, true, false}, {7, 7, 7, 3, 3, 3});
}

TEST(PairedComparison, CountsTheFourOutcomesAndTheDifference) {
  const auto c = six_clips();
  EXPECT_EQ(c.clips, 6);
  EXPECT_EQ(c.both_right, 2);
  EXPECT_EQ(c.only_a_right, 1);
  EXPECT_EQ(c.only_b_right, 2);
  EXPECT_EQ(c.both_wrong, 1);
  EXPECT_DOUBLE_EQ(c.accuracy_a, 0.5);
  EXPECT_DOUBLE_EQ(c.accuracy_b, 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(c.difference, 4.0 / 6.0 - 0.5);
}

TEST(PairedComparison, StandardErrorsMatchAHandComputedCase) {
  // Differences d = 0, -1, 1, 1, 0, 0 with mean 1/6: squared deviations 2 (5/6)^2 + (7/6)^2 +
  // 3 (1/6)^2 = 17/6, sample variance 17/30, standard error sqrt(17/30 / 6).
  // Clusters: 3 holds d = 1, 0, 0 (sum 1, centred 1 - 3/6 = 1/2), 7 holds 0, -1, 1 (centred
  // -1/2): CR1 = sqrt(2/1 * (1/4 + 1/4)) / 6 = 1/6.
  const auto c = six_clips();
  EXPECT_NEAR(c.standard_error_independent, std::sqrt(17.0 / 180.0), 1e-15);
  EXPECT_NEAR(c.standard_error_clustered, 1.0 / 6.0, 1e-15);
}

TEST(PairedComparison, ReportsEachClusterInAscendingOrder) {
  const auto c = six_clips();
  ASSERT_EQ(c.clusters.size(), 2u);
  EXPECT_EQ(c.clusters[0].cluster, 3);
  EXPECT_EQ(c.clusters[0].clips, 3);
  EXPECT_DOUBLE_EQ(c.clusters[0].accuracy_a, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.clusters[0].accuracy_b, 2.0 / 3.0);
  EXPECT_EQ(c.clusters[1].cluster, 7);
  EXPECT_DOUBLE_EQ(c.clusters[1].accuracy_a, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.clusters[1].accuracy_b, 2.0 / 3.0);
}

TEST(PairedComparison, IdenticalRecognizersDifferByNothing) {
  const std::vector<bool> right = {true, false, true, true};
  const auto c = compare_paired(right, right, {1, 1, 2, 2});
  EXPECT_EQ(c.only_a_right, 0);
  EXPECT_EQ(c.only_b_right, 0);
  EXPECT_DOUBLE_EQ(c.difference, 0.0);
  EXPECT_DOUBLE_EQ(c.standard_error_independent, 0.0);
  EXPECT_DOUBLE_EQ(c.standard_error_clustered, 0.0);
  EXPECT_DOUBLE_EQ(c.mcnemar_p, 1.0);
}

TEST(PairedComparison, OneClusterOrOneClipHasNoStandardError) {
  const auto one_cluster = compare_paired({true, false}, {false, true}, {4, 4});
  EXPECT_DOUBLE_EQ(one_cluster.standard_error_clustered, 0.0);
  EXPECT_DOUBLE_EQ(one_cluster.standard_error_independent,
                   1.0);  // d = -1, 1: sd sqrt(2), / sqrt(2)
  const auto one_clip = compare_paired({true}, {false}, {4});
  EXPECT_DOUBLE_EQ(one_clip.standard_error_independent, 0.0);
  EXPECT_EQ(compare_paired({}, {}, {}).clips, 0);
}

TEST(PairedComparison, McNemarMatchesTheBinomialTail) {
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(0, 0), 1.0);
  EXPECT_NEAR(mcnemar_exact_p(0, 10), 2.0 / 1024.0, 1e-15);
  EXPECT_NEAR(mcnemar_exact_p(8, 2), 2.0 * (1 + 10 + 45) / 1024.0, 1e-15);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(1, 2), 1.0);  // 2 (1 + 3) / 8 is capped at 1
  EXPECT_NEAR(mcnemar_exact_p(32, 20), mcnemar_exact_p(20, 32), 1e-15);
}

}  // namespace
}  // namespace digfleet::perception
