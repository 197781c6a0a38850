#pragma once
// Multi-view testing, as video recognizers are tested on several clips of one video: a clip's
// class probabilities are the mean over the whole clip and sub-windows of it. Each view selects
// its own representative frames (K-means over its own frames), so the views see the gesture at
// different moments, and their errors are partly independent. Pure functions.

#include <array>
#include <vector>

#include "digfleet/perception/gesture_model.hpp"

namespace digfleet::perception {

struct ViewConfig {
  int views = 5;         // the whole clip and views - 1 sub-windows; 1: the whole clip only
  int view_frames = 63;  // frames per sub-window (3/4 of the 84-frame window)
};

using ClassProbabilities = std::array<double, kClassCount>;

// First frames of the sub-windows: views - 1 windows of view_frames, evenly spaced from the
// clip's first frame to its last (starts rounded to frames), in order. Empty when views <= 1
// or the clip is not longer than a sub-window. For 84 frames and the defaults: 0, 7, 14, 21.
std::vector<int> view_starts(int clip_frames, const ViewConfig& config = {});

// The element-wise mean of the views' probabilities (all zero when there are none).
ClassProbabilities mean_probabilities(const std::vector<ClassProbabilities>& views);

// The prediction the mean probabilities make: arg max (the first on ties) and its probability.
Prediction prediction_from(const ClassProbabilities& probabilities);

}  // namespace digfleet::perception
