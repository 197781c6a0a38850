#include "digfleet/interpreter/segmenter.hpp"

#include <algorithm>
#include <string>

namespace digfleet::interpreter {

Status validate(const SegmenterConfig& c) {
  auto probability = [](double p) { return p >= 0.0 && p <= 1.0; };
  if (!probability(c.enter_threshold)) return Error{"segmenter.enter_threshold must be in [0, 1]"};
  if (!probability(c.exit_threshold)) return Error{"segmenter.exit_threshold must be in [0, 1]"};
  if (c.exit_threshold > c.enter_threshold) {
    return Error{"segmenter.exit_threshold must not exceed segmenter.enter_threshold"};
  }
  if (!probability(c.stop_enter_threshold))
    return Error{"segmenter.stop_enter_threshold must be in [0, 1]"};
  if (c.enter_windows < 1) return Error{"segmenter.enter_windows must be at least 1"};
  if (c.stop_enter_windows < 1) return Error{"segmenter.stop_enter_windows must be at least 1"};
  if (!(c.window_period_s > 0)) return Error{"segmenter.window_period_s must be > 0"};
  if (c.min_duration_s < 0) return Error{"segmenter.min_duration_s must be >= 0"};
  if (c.refractory_s < 0) return Error{"segmenter.refractory_s must be >= 0"};
  return Status::success();
}

TokenSegmenter::TokenSegmenter(SegmenterConfig config) : config_(config) {}

std::optional<GestureToken> TokenSegmenter::close_active() {
  if (!active_) return std::nullopt;
  active_ = false;
  refractory_until_s_ = current_.end_s + config_.refractory_s;
  if (current_emitted_) return std::nullopt;
  const double duration = current_.end_s - current_.start_s + config_.window_period_s;
  if (duration + 1e-9 < config_.min_duration_s) return std::nullopt;
  return current_;
}

std::vector<GestureToken> TokenSegmenter::push(const ClassScores& scores) {
  std::vector<GestureToken> out;
  const double t = std::max(scores.time_s, last_time_s_);
  last_time_s_ = t;
  const auto& p = scores.probabilities;
  if (active_) {
    const double held = p[static_cast<std::size_t>(current_.gesture)];
    if (held >= config_.exit_threshold) {
      // Repeated windows of the same gesture extend one token.
      current_.confidence =
          (current_.confidence * current_windows_ + held) / (current_windows_ + 1);
      ++current_windows_;
      current_.end_s = t;
      return out;
    }
    if (auto token = close_active()) out.push_back(*token);
  }
  const int best = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  const double probability = p[static_cast<std::size_t>(best)];
  const bool stop = best == kStopGesture;
  const double threshold = stop ? config_.stop_enter_threshold : config_.enter_threshold;
  const int needed = stop ? config_.stop_enter_windows : config_.enter_windows;
  if (best == kNullGesture || probability < threshold || (!stop && t < refractory_until_s_)) {
    candidate_ = kNullGesture;  // null (or doubt) separates tokens
    candidate_windows_ = 0;
    return out;
  }
  if (best != candidate_) {
    candidate_ = best;
    candidate_windows_ = 0;
    candidate_start_s_ = t;
    candidate_sum_ = 0;
  }
  ++candidate_windows_;
  candidate_sum_ += probability;
  if (candidate_windows_ >= needed) {
    active_ = true;
    current_ = {best, candidate_start_s_, t, candidate_sum_ / candidate_windows_};
    current_windows_ = candidate_windows_;
    current_emitted_ = stop;
    if (stop) out.push_back(current_);  // safety: stop does not wait for the gesture to end
    candidate_ = kNullGesture;
    candidate_windows_ = 0;
  }
  return out;
}

std::optional<double> TokenSegmenter::open_since_s() const {
  if (active_ && !current_emitted_) return current_.start_s;
  if (!active_ && candidate_ != kNullGesture && candidate_windows_ > 0) return candidate_start_s_;
  return std::nullopt;
}

std::vector<GestureToken> TokenSegmenter::finish() {
  std::vector<GestureToken> out;
  if (auto token = close_active()) out.push_back(*token);
  return out;
}

}  // namespace digfleet::interpreter
