#include "digfleet/scenarios/moving_camera.hpp"

#include <algorithm>
#include <cmath>

namespace digfleet::scenarios {

bool camera_moving(double speed_mps, double turn_rate_rps, const MovingCameraSettings& settings) {
  return std::abs(speed_mps) > settings.moving_speed_mps ||
         std::abs(turn_rate_rps) > settings.moving_turn_rate_rps;
}

MotionHistory::MotionHistory(int window_frames) : window_frames_(std::max(1, window_frames)) {}

void MotionHistory::push(bool moving) {
  flags_.push_back(moving);
  moving_ += moving ? 1 : 0;
  if (static_cast<int>(flags_.size()) > window_frames_) {
    moving_ -= flags_.front() ? 1 : 0;
    flags_.pop_front();
  }
}

void MotionHistory::clear() {
  flags_.clear();
  moving_ = 0;
}

double MotionHistory::moving_fraction() const {
  return flags_.empty() ? 0.0 : static_cast<double>(moving_) / static_cast<double>(flags_.size());
}

std::optional<GestureProbabilities> gate_moving_window(const GestureProbabilities& probabilities,
                                                       double moving_fraction,
                                                       const std::vector<int>& halting,
                                                       const MovingCameraSettings& settings) {
  if (moving_fraction <= settings.max_moving_fraction) return std::nullopt;
  GestureProbabilities gated{};
  for (int c = 0; c < interpreter::kGestureCount; ++c) {
    const bool kept = c == interpreter::kNullGesture ||
                      std::find(halting.begin(), halting.end(), c) != halting.end();
    (kept ? gated[static_cast<std::size_t>(c)]
          : gated[static_cast<std::size_t>(interpreter::kNullGesture)]) +=
        probabilities[static_cast<std::size_t>(c)];
  }
  return gated;
}

}  // namespace digfleet::scenarios
