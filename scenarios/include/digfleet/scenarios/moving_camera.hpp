#pragma once
// The moving-camera gate. A robot's camera window recorded while the robot drove or turned holds
// the camera's own motion in DiG-Net's flow channels besides the person's, a view the model never
// had in training (the generator's cameras stand still). In the library scenarios every false
// token came within 3.3 s of the watching robot's own motion. So such a window may still halt a
// robot (the grammar's stop and cancel gestures keep their probability) but never start one:
// every other gesture's probability goes to null. Pure functions and a small value type.

#include <array>
#include <deque>
#include <optional>
#include <vector>

#include "digfleet/interpreter/vocabulary.hpp"

namespace digfleet::scenarios {

struct MovingCameraSettings {
  // Of the window's frames; a window with more moving frames than this is gated. 1 turns the
  // gate off. 0.1 of 84 frames: the windows ending less than 76 frames after the robot stopped
  // (3.6 s at the scenarios' 21 fps).
  double max_moving_fraction = 0.1;
  double moving_speed_mps = 0.05;     // m/s: a frame is moving above this speed ...
  double moving_turn_rate_rps = 0.1;  // rad/s: ... or this turn rate
};

// Whether a camera on a robot with this odometry (m/s along its heading, rad/s) is moving.
bool camera_moving(double speed_mps, double turn_rate_rps, const MovingCameraSettings& settings);

// The moving flags of a camera's last `window_frames` frames, as its recognizer saw them.
class MotionHistory {
 public:
  explicit MotionHistory(int window_frames);
  void push(bool moving);
  void clear();
  // Of the frames kept, 0 when none.
  double moving_fraction() const;

 private:
  std::deque<bool> flags_;
  int window_frames_;
  int moving_ = 0;
};

using GestureProbabilities = std::array<double, interpreter::kGestureCount>;

// Nothing when at most settings.max_moving_fraction of the window's frames moved; otherwise the
// gated probabilities: every gesture outside `halting` moves its probability to null.
std::optional<GestureProbabilities> gate_moving_window(const GestureProbabilities& probabilities,
                                                       double moving_fraction,
                                                       const std::vector<int>& halting,
                                                       const MovingCameraSettings& settings);

}  // namespace digfleet::scenarios
