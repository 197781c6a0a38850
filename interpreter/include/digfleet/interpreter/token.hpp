#pragma once
// Values that flow into the interpreter: per-window class scores from the recognizer, and the
// gesture tokens segmented from them.

#include <array>

#include "digfleet/interpreter/vocabulary.hpp"

namespace digfleet::interpreter {

// One recognition window's class probabilities (they need not sum to 1).
struct ClassScores {
  double time_s = 0.0;  // end of the window
  std::array<double, kGestureCount> probabilities{};
};

struct GestureToken {
  int gesture = kNullGesture;  // class id
  double start_s = 0.0;        // first window above the entry threshold
  double end_s = 0.0;          // last window above the exit threshold
  double confidence = 0.0;     // mean probability of the gesture over its windows
};

}  // namespace digfleet::interpreter
