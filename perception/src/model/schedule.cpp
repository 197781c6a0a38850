#include "model/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace digfleet::perception::model {

double warmup_cosine(double peak, double floor, int64_t warmup_steps, int64_t step, int64_t total) {
  if (step < warmup_steps) return peak * double(step + 1) / double(warmup_steps);
  const double progress =
      double(step - warmup_steps) / double(std::max<int64_t>(1, total - warmup_steps));
  return floor + 0.5 * (peak - floor) * (1 + std::cos(std::numbers::pi * std::min(1.0, progress)));
}

double cosine_annealed(double peak, int64_t step, int64_t total) {
  return 0.5 * peak *
         (1 + std::cos(std::numbers::pi * static_cast<double>(step) /
                       static_cast<double>(std::max<int64_t>(1, total))));
}

}  // namespace digfleet::perception::model
