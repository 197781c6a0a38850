#pragma once
// Token segmentation: a stream of per-window class scores (one every `stride` frames) becomes
// gesture tokens. Hysteresis (enter above one threshold for m windows, leave below another),
// a minimum duration, repeated windows merged into one token, null as the separator, a faster
// path for stop, and a refractory time after each token.

#include <optional>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/token.hpp"

namespace digfleet::interpreter {

struct SegmenterConfig {
  double enter_threshold = 0.6;       // probability a gesture must reach to start a token
  double exit_threshold = 0.4;        // ... and stay above to continue it
  int enter_windows = 2;              // consecutive windows above enter_threshold
  double min_duration_s = 0.4;        // shorter tokens are flicker and are dropped
  double window_period_s = 4.0 / 21;  // time between windows (stride / fps); a token lasts
                                      // from its first window to one period past its last
  double refractory_s = 0.3;          // no new token (except stop) this long after one ends
  // Safety: stop enters on one window at a lower threshold and is emitted at onset, not at its end.
  double stop_enter_threshold = 0.5;
  int stop_enter_windows = 1;
};

// Checks a configuration; the error names the field.
Status validate(const SegmenterConfig& config);

class TokenSegmenter {
 public:
  explicit TokenSegmenter(SegmenterConfig config = {});

  // Consumes one window (times must not decrease) and returns the tokens it completes.
  std::vector<GestureToken> push(const ClassScores& scores);
  // Ends the stream: a gesture still held becomes a token if long enough.
  std::vector<GestureToken> finish();
  // When the gesture being segmented now began: an open token not yet emitted, or one still
  // gathering its entry windows; none while the stream shows no gesture. A sequence waiting for
  // its next token should not time out while that token is under way.
  std::optional<double> open_since_s() const;

 private:
  std::optional<GestureToken> close_active();

  SegmenterConfig config_;
  int candidate_ = kNullGesture;  // gesture accumulating entry windows
  int candidate_windows_ = 0;
  double candidate_start_s_ = 0;
  double candidate_sum_ = 0;
  bool active_ = false;  // a token is open
  GestureToken current_;
  int current_windows_ = 0;
  bool current_emitted_ = false;  // stop tokens are emitted at onset
  double refractory_until_s_ = -1e300;
  double last_time_s_ = -1e300;
};

}  // namespace digfleet::interpreter
