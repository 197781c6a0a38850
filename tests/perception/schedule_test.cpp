// The trainers' learning-rate schedules (perception/src/model/schedule.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model/schedule.hpp"

namespace digfleet::perception::model {
namespace {

TEST(Schedule, CosineAnnealingFallsAlongHalfACosineFromThePeakToZero) {
  EXPECT_DOUBLE_EQ(cosine_annealed(2e-3, 0, 10), 2e-3);
  EXPECT_DOUBLE_EQ(cosine_annealed(2e-3, 5, 10), 1e-3);
  EXPECT_NEAR(cosine_annealed(2e-3, 10, 10), 0.0, 1e-18);
  EXPECT_DOUBLE_EQ(cosine_annealed(2e-3, 0, 0), 2e-3);  // no steps: the peak
  EXPECT_GT(cosine_annealed(2e-3, 3, 10), cosine_annealed(2e-3, 4, 10));
  // The bench programs' form, pi * step / total, to the bit.
  EXPECT_EQ(cosine_annealed(2e-3, 7, 90), 0.5 * 2e-3 * (1 + std::cos(M_PI * 7 / 90.0)));
}

TEST(Schedule, WarmUpRisesLinearlyThenTheCosineFallsToTheFloor) {
  // 4 warm-up steps to 1e-3, then 8 steps of cosine down to 1e-5.
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 0, 12), 0.25e-3);
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 3, 12), 1e-3);
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 4, 12), 1e-3);
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 8, 12), 1e-5 + 0.5 * (1e-3 - 1e-5));
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 12, 12), 1e-5);
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 4, 30, 12), 1e-5);  // past the end: the floor
  EXPECT_DOUBLE_EQ(warmup_cosine(1e-3, 1e-5, 0, 0, 12), 1e-3);   // no warm-up
}

}  // namespace
}  // namespace digfleet::perception::model
