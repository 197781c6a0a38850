#pragma once
// The learning-rate schedules of the trainers (DiG-Net's, the CNN detector's, the pose route's).
// Pure. Private to digfleet_perception.

#include <cstdint>

namespace digfleet::perception::model {

// A linear warm-up, then half a cosine: at 0-based `step` below `warmup_steps`, peak (step + 1) /
// warmup_steps; after it, from `peak` down to `floor` along half a cosine over the remaining
// steps of `total`, and `floor` from `total` on.
double warmup_cosine(double peak, double floor, int64_t warmup_steps, int64_t step, int64_t total);

// Half a cosine from `peak` to 0 over `total` steps: peak (1 + cos(pi step / total)) / 2 (the
// peak when there are no steps).
double cosine_annealed(double peak, int64_t step, int64_t total);

}  // namespace digfleet::perception::model
