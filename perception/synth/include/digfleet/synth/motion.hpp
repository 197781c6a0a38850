#pragma once
// Motions: what a performer is doing at time t. A Motion gives the body pose (body frame) and
// how far the root has moved (walking), for any time, so renderers can sample sub-frame times
// for motion blur and robot cameras can sample whatever time the simulator is at.

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "digfleet/core/rng.hpp"
#include "digfleet/synth/gesture.hpp"
#include "digfleet/synth/performer.hpp"

namespace digfleet::synth {

struct ActorPose {
  BodyPose body;
  Vec3 root_offset{0, 0, 0};  // root displacement in the body frame at t = 0 (metres)
  double root_yaw_rad = 0.0;  // extra heading about +y relative to the placement
};

class Motion {
 public:
  Motion() = default;
  Motion(const Motion&) = delete;
  Motion& operator=(const Motion&) = delete;
  virtual ~Motion() = default;
  virtual ActorPose at(double t_s) const = 0;
};

// Unrelated activities that make up the null class.
enum class NullActivity : int {
  kStanding,
  kWalkingAcross,
  kLookingAround,
  kScratchingHead,
  kAdjustingClothing,
  kTalking,
  kWavingToSomeoneElse,
};
inline constexpr int kNullActivityCount = 7;
std::string_view null_activity_name(NullActivity activity);

// How one clip performs its gesture. random_gesture_style() draws one from the paper's ranges.
struct GestureStyle {
  double speed = 1.0;                   // tempo multiplier, 0.7..1.4
  double amplitude = 1.0;               // motion size multiplier, 0.8..1.25
  int repetitions = 3;                  // cycles of a dynamic gesture
  Side arm = Side::kRight;              // the performing arm
  double start_s = 0.4;                 // when the arm starts to rise (s from clip start)
  double hold_s = 1.6;                  // how long a static gesture is held (s at speed 1)
  bool circle_clockwise = false;        // turn-around, as the performer sees it
  double pointing_azimuth_rad = 0.5;    // pointing: from +z towards the arm's side
  double pointing_elevation_rad = 0.0;  // pointing: above the horizontal
  NullActivity null_activity = NullActivity::kStanding;
  double sway_m = 0.008;           // idle sway amplitude of the upper body (metres)
  double breathing_m = 0.004;      // chest rise amplitude (metres)
  double weight_shift_m = 0.02;    // slow lateral pelvis shift amplitude (metres)
  double walking_speed_mps = 1.2;  // null walking-across pace
  std::uint64_t idle_seed = 0;     // phases of sway, breathing, weight shifts
  bool idle_motion = true;         // false: no sway, breathing or weight shift (tests)
};

// Phases of a gesture (seconds from clip start): the arm rises, the gesture is exhibited over
// [active_start, active_end], the arm lowers.
struct GestureTiming {
  double raise_start_s = 0;
  double active_start_s = 0;
  double active_end_s = 0;
  double lower_end_s = 0;
};

// One cycle of a dynamic gesture at speed 1 (seconds).
double gesture_period_s(Gesture gesture);
GestureTiming gesture_timing(Gesture gesture, const GestureStyle& style);

// Draws a style whose whole gesture fits in [0, clip_duration_s].
GestureStyle random_gesture_style(Gesture gesture, const PerformerTraits& traits, Rng& rng,
                                  double clip_duration_s);

// A gesture (or a procedural null activity) performed with a style.
class GestureMotion final : public Motion {
 public:
  GestureMotion(const Skeleton& skeleton, Gesture gesture, GestureStyle style);
  ActorPose at(double t_s) const override;
  const GestureTiming& timing() const { return timing_; }
  Gesture gesture() const { return gesture_; }

 private:
  Skeleton skeleton_;
  Gesture gesture_;
  GestureStyle style_;
  GestureTiming timing_;
  BodyPose rest_;
};

// A sequence of motions one after the other: motion i runs on [start_i, start_{i+1}) with its
// own local clock starting at start_i (seconds).
class SequenceMotion final : public Motion {
 public:
  void append(double start_s, std::shared_ptr<const Motion> motion);
  ActorPose at(double t_s) const override;

 private:
  struct Part {
    double start_s;
    std::shared_ptr<const Motion> motion;
  };
  std::vector<Part> parts_;
};

}  // namespace digfleet::synth
