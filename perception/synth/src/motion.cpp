#include "digfleet/synth/motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace digfleet::synth {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRaiseS = 0.45;  // arm raise and lower time at speed 1 (s)
// Fraction of a cycle that the commanding stroke of go-up, go-down, move-right and move-left takes:
// fast in the commanded direction, slower back.
constexpr double kCommandStroke = 0.35;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// 0 at rest, 1 while the gesture is exhibited, smooth in between.
double envelope(const GestureTiming& timing, double t) {
  if (t <= timing.raise_start_s || t >= timing.lower_end_s) return 0.0;
  if (t < timing.active_start_s) {
    return smoothstep((t - timing.raise_start_s) / (timing.active_start_s - timing.raise_start_s));
  }
  if (t <= timing.active_end_s) return 1.0;
  return 1.0 - smoothstep((t - timing.active_end_s) / (timing.lower_end_s - timing.active_end_s));
}

// Asymmetric stroke: rises 0 -> 1 over the first `stroke` fraction of a cycle, returns over the
// rest; smooth at both ends.
double stroke_cycle(double phase, double stroke) {
  phase -= std::floor(phase);
  if (phase < stroke) return smoothstep(phase / stroke);
  return 1.0 - smoothstep((phase - stroke) / (1.0 - stroke));
}

Vec3 orthonormalized(const Vec3& normal, const Vec3& finger) {
  Vec3 n = normal - finger * normal.dot(finger);
  if (n.norm() < 1e-9) n = finger.unitOrthogonal();
  return n.normalized();
}

Vec3 nlerp(const Vec3& a, const Vec3& b, double t) {
  Vec3 v = a * (1 - t) + b * t;
  if (v.norm() < 1e-9) v = t < 0.5 ? a : b;
  return v.normalized();
}

struct ArmTarget {
  Vec3 wrist;  // body frame
  Vec3 finger_direction;
  Vec3 palm_normal;
  HandShape shape = HandShape::kOpen;
  double flex = 0;
  Vec3 pole{0, -1, -0.3};  // where the elbow points (body frame, unnormalized)
};

struct IdleOffsets {
  Vec3 upper_body{0, 0, 0};  // translation of everything above the hips
  double chest_rise = 0;     // breathing
  double pelvis_shift = 0;   // lateral weight shift
  double head_yaw = 0;
};

IdleOffsets idle_offsets(const GestureStyle& style, double t) {
  IdleOffsets idle;
  if (!style.idle_motion) return idle;
  Rng rng(style.idle_seed);
  const double phase_sway = rng.uniform(0, 2 * kPi);
  const double phase_sway_z = rng.uniform(0, 2 * kPi);
  const double phase_breath = rng.uniform(0, 2 * kPi);
  const double phase_shift = rng.uniform(0, 2 * kPi);
  const double breath_hz = rng.uniform(0.2, 0.33);
  const double sway_hz = rng.uniform(0.15, 0.35);
  idle.upper_body = {style.sway_m * std::sin(2 * kPi * sway_hz * t + phase_sway), 0,
                     0.6 * style.sway_m * std::sin(2 * kPi * sway_hz * 0.7 * t + phase_sway_z)};
  idle.chest_rise = style.breathing_m * std::sin(2 * kPi * breath_hz * t + phase_breath);
  // Weight shifts: slow and mostly held on one leg, then the other.
  idle.pelvis_shift =
      style.weight_shift_m * std::tanh(2.5 * std::sin(2 * kPi * 0.08 * t + phase_shift));
  idle.head_yaw = 0.08 * std::sin(2 * kPi * 0.11 * t + phase_sway);
  return idle;
}

}  // namespace

std::string_view null_activity_name(NullActivity activity) {
  switch (activity) {
    case NullActivity::kStanding:
      return "standing";
    case NullActivity::kWalkingAcross:
      return "walking-across";
    case NullActivity::kLookingAround:
      return "looking-around";
    case NullActivity::kScratchingHead:
      return "scratching-head";
    case NullActivity::kAdjustingClothing:
      return "adjusting-clothing";
    case NullActivity::kTalking:
      return "talking";
    case NullActivity::kWavingToSomeoneElse:
      return "waving-to-someone-else";
  }
  return "standing";
}

double gesture_period_s(Gesture gesture) {
  switch (gesture) {
    case Gesture::kGoBack:
      return 0.7;
    case Gesture::kGoUp:
      return 0.9;
    case Gesture::kGoDown:
      return 0.9;
    case Gesture::kMoveRight:
      return 0.9;
    case Gesture::kMoveLeft:
      return 0.9;
    case Gesture::kTurnAround:
      return 0.8;
    case Gesture::kBeckoning:
      return 0.55;
    case Gesture::kFollowMe:
      return 0.5;
    default:
      return 1.0;  // static gestures and null: no cycle
  }
}

GestureTiming gesture_timing(Gesture gesture, const GestureStyle& style) {
  GestureTiming timing;
  const double raise = kRaiseS / style.speed;
  const double active = gesture == Gesture::kNull ? 1e9
                        : is_static_gesture(gesture)
                            ? style.hold_s / style.speed
                            : style.repetitions * gesture_period_s(gesture) / style.speed;
  timing.raise_start_s = style.start_s;
  timing.active_start_s = style.start_s + raise;
  timing.active_end_s = timing.active_start_s + active;
  timing.lower_end_s = timing.active_end_s + raise;
  return timing;
}

GestureStyle random_gesture_style(Gesture gesture, const PerformerTraits& traits, Rng& rng,
                                  double clip_duration_s) {
  GestureStyle style;
  style.speed = rng.uniform(0.7, 1.4);
  style.amplitude = rng.uniform(0.8, 1.25);
  style.arm = rng.bernoulli(0.8) ? traits.dominant_arm : opposite(traits.dominant_arm);
  style.hold_s = rng.uniform(1.2, 2.2);
  style.circle_clockwise = rng.bernoulli(0.5);
  style.pointing_azimuth_rad = rng.uniform(0.2, 1.3);
  style.pointing_elevation_rad = rng.uniform(-0.25, 0.35);
  style.null_activity = static_cast<NullActivity>(rng.uniform_int(0, kNullActivityCount - 1));
  style.sway_m = rng.uniform(0.003, 0.015);
  style.breathing_m = rng.uniform(0.002, 0.006);
  style.weight_shift_m = rng.uniform(0.0, 0.035);
  style.walking_speed_mps = rng.uniform(0.9, 1.5);
  style.idle_seed = rng.next_u64();
  // As many repetitions as the clip allows (2..4), then a start time that fits the whole gesture.
  const double margin = 0.1;
  style.repetitions = rng.uniform_int(2, 4);
  style.start_s = 0;
  auto duration = [&] {
    const GestureTiming t = gesture_timing(gesture, style);
    return t.lower_end_s - t.raise_start_s;
  };
  if (gesture != Gesture::kNull) {
    while (style.repetitions > 1 && duration() > clip_duration_s - 2 * margin) --style.repetitions;
    for (int i = 0;
         i < 20 && is_static_gesture(gesture) && duration() > clip_duration_s - 2 * margin; ++i) {
      style.hold_s *= 0.8;
    }
    // Rare: slow and long. The raise and lower phases do not shrink with speed, so a clip
    // shorter than them cannot hold the gesture: bound the search and start at the margin.
    for (int i = 0; i < 60 && duration() > clip_duration_s - 2 * margin; ++i) style.speed *= 1.05;
    const double latest_start = clip_duration_s - margin - duration();
    style.start_s = latest_start > margin ? rng.uniform(margin, latest_start) : margin;
  }
  return style;
}

GestureMotion::GestureMotion(const Skeleton& skeleton, Gesture gesture, GestureStyle style)
    : skeleton_(skeleton),
      gesture_(gesture),
      style_(style),
      timing_(gesture_timing(gesture, style)),
      rest_(rest_pose(skeleton)) {}

namespace {

// The target of the performing arm during the active interval; tau in seconds since the active
// interval began, scaled by the speed.
ArmTarget active_target(Gesture gesture, const GestureStyle& style, const Skeleton& s,
                        const BodyPose& pose, double tau) {
  const double sx = lateral_sign(style.arm);
  const Vec3 shoulder = pose.joints[shoulder_joint(style.arm)];
  const double L = s.arm_reach_m();
  const double A = style.amplitude;
  const double cycles = tau / gesture_period_s(gesture);
  const Vec3 up{0, 1, 0}, forward{0, 0, 1};
  ArmTarget t;
  t.pole = {sx * 1.0, -1.0, -0.4};
  switch (gesture) {
    case Gesture::kGoBack: {
      const double push = 0.5 - 0.5 * std::cos(2 * kPi * cycles);
      t.wrist = shoulder + Vec3{-sx * 0.08 * L, -0.32 * L, (0.42 + 0.3 * A * push) * L};
      t.finger_direction = up;
      t.palm_normal = forward;
      break;
    }
    case Gesture::kStop: {
      t.wrist = shoulder + Vec3{-sx * 0.08 * L, -0.08 * L, 0.93 * L};
      t.finger_direction = up;
      t.palm_normal = forward;
      break;
    }
    case Gesture::kGoUp: {
      // The upturned palm strokes fast upwards, from the chest to above the head, and sinks back
      // slower: the hand works in the upper half of the reach.
      const double lift = stroke_cycle(cycles, kCommandStroke);
      t.wrist = shoulder + Vec3{sx * 0.06 * L, (-0.28 + 0.78 * A * lift) * L, 0.4 * L};
      t.finger_direction = forward;
      t.palm_normal = up;
      break;
    }
    case Gesture::kGoDown: {
      // The downturned palm strokes fast downwards, from the waist to beside the thigh, and rises
      // back slower: the hand works in the lower half of the reach.
      const double drop = stroke_cycle(cycles, kCommandStroke);
      t.wrist = shoulder + Vec3{sx * 0.1 * L, (-0.22 - 0.62 * A * drop) * L, 0.45 * L};
      t.finger_direction = forward;
      t.palm_normal = -up;
      break;
    }
    case Gesture::kBeckoning: {
      // The fingers of the upturned palm curl towards the body, and the forearm draws in with them.
      const double curl = 0.5 - 0.5 * std::cos(2 * kPi * cycles);
      t.wrist = shoulder +
                Vec3{-sx * 0.05 * L, (-0.45 + 0.1 * A * curl) * L, (0.6 - 0.18 * A * curl) * L};
      t.finger_direction = forward;
      t.palm_normal = up;
      t.shape = HandShape::kFlexing;
      t.flex = curl;
      break;
    }
    case Gesture::kMoveRight:
    case Gesture::kMoveLeft: {
      // A fast stroke out towards the performer's right (-x) or left (+x), a slower return: the
      // sweep runs from in front of the body to the arm held out on that side, whichever arm
      // makes it (the other arm crosses the body).
      const double direction = gesture == Gesture::kMoveRight ? -1.0 : 1.0;
      const double stroke = stroke_cycle(cycles, kCommandStroke);
      const double own_side = direction == sx ? 1.0 : 0.0;
      const double start = (0.05 - 0.1 * own_side) * L;  // behind the midline when crossing
      const double reach = (0.3 + 0.35 * own_side) * A * L;
      const double x = direction * (start + reach * stroke);
      t.wrist = {x, shoulder.y() - 0.15 * L, shoulder.z() + (0.45 - 0.15 * own_side) * L};
      t.finger_direction = up;
      t.palm_normal = {direction, 0, 0};
      t.pole = {sx * 1.0, -1.0, -0.2};
      break;
    }
    case Gesture::kTurnAround: {
      const double turn = (style.circle_clockwise ? -1.0 : 1.0) * 2 * kPi * cycles;
      const double radius = 0.2 * A * L;
      const Vec3 centre = shoulder + Vec3{-sx * 0.05 * L, 0.2 * L, 0.45 * L};
      // Circle in the frontal plane, seen by the performer as (clockwise ? cw : ccw).
      t.wrist = centre + radius * Vec3{-std::cos(turn), std::sin(turn), 0};
      t.finger_direction = up;
      t.palm_normal = forward;
      t.shape = HandShape::kIndexPointing;
      break;
    }
    case Gesture::kPointing: {
      const double az = style.pointing_azimuth_rad, el = style.pointing_elevation_rad;
      const Vec3 direction{sx * std::sin(az) * std::cos(el), std::sin(el),
                           std::cos(az) * std::cos(el)};
      t.wrist = shoulder + 0.98 * L * direction;
      t.finger_direction = direction;
      t.palm_normal = -up;
      t.shape = HandShape::kIndexPointing;
      t.pole = {sx * 0.3, -1.0, -0.2};
      break;
    }
    case Gesture::kThumbsUp:
    case Gesture::kThumbsDown: {
      // Thumbs-up holds the fist raised beside the shoulder, thumbs-down the forearm lowered in
      // front of the waist: the arm differs as well as the thumb, as people show it far away.
      const bool thumb_up = gesture == Gesture::kThumbsUp;
      t.wrist = thumb_up ? shoulder + Vec3{sx * 0.12 * L, -0.02 * L, 0.42 * L}
                         : shoulder + Vec3{-sx * 0.08 * L, -0.62 * L, 0.55 * L};
      t.finger_direction = forward;
      t.palm_normal = {-sx, 0, 0};  // fist with the palm towards the midline
      t.shape = thumb_up ? HandShape::kThumbUp : HandShape::kThumbDown;
      break;
    }
    case Gesture::kFollowMe: {
      // The open palm taps the top of the head: palm centre on the scalp at the bottom of a tap.
      const double lift = 0.5 - 0.5 * std::cos(2 * kPi * cycles);
      const Vec3 head = pose.joints[kHead];
      const Vec3 fingers = Vec3{-sx * 0.8, 0, 0.6}.normalized();
      const Vec3 palm_on_scalp = head + Vec3{0, s.head_radius_m + 0.012, 0};
      const Vec3 palm = palm_on_scalp + Vec3{0, 0.12 * A * lift, 0};
      t.wrist = palm - fingers * (0.4 * s.hand_m);
      t.finger_direction = fingers;
      t.palm_normal = -up;
      t.pole = {sx * 1.0, 0.2, 0.1};
      break;
    }
    case Gesture::kNull:
      break;
  }
  t.palm_normal = orthonormalized(t.palm_normal, t.finger_direction);
  return t;
}

// Procedural null activities that move the arms; returns false for arms at rest.
bool null_arm_target(const GestureStyle& style, const Skeleton& s, const BodyPose& pose, Side side,
                     double t, ArmTarget& out) {
  const double sx = lateral_sign(side);
  const Vec3 shoulder = pose.joints[shoulder_joint(side)];
  const double L = s.arm_reach_m();
  const bool active_arm = side == style.arm;
  Rng rng(style.idle_seed ^ 0xA11CEull);
  const double f1 = rng.uniform(0.6, 1.4), f2 = rng.uniform(1.1, 2.3), ph = rng.uniform(0, 6.28);
  switch (style.null_activity) {
    case NullActivity::kScratchingHead: {
      if (!active_arm) return false;
      const Vec3 head = pose.joints[kHead];
      const double scratch = 0.012 * std::sin(2 * kPi * 3.5 * t);
      out.wrist = head + Vec3{sx * (s.head_radius_m + 0.03), 0.02 + scratch, -0.05} -
                  Vec3{0, 0.4 * s.hand_m, 0};
      out.finger_direction = Vec3{-sx * 0.3, 1, -0.2}.normalized();
      out.palm_normal = {-sx, 0, 0};
      out.shape = HandShape::kFlexing;
      out.flex = 0.5 + 0.3 * std::sin(2 * kPi * 3.5 * t);
      out.pole = {sx, 0.2, 0.2};
      break;
    }
    case NullActivity::kAdjustingClothing: {
      const double tug = 0.5 - 0.5 * std::cos(2 * kPi * 0.7 * t + (active_arm ? 0 : 0.5));
      out.wrist = Vec3{sx * 0.12, s.pelvis_height_m + 0.05 + 0.06 * tug, 0.12};
      out.finger_direction = Vec3{-sx, -0.3, 0.2}.normalized();
      out.palm_normal = {0, 0, -1};
      out.shape = HandShape::kFist;
      out.pole = {sx, -0.5, -0.5};
      break;
    }
    case NullActivity::kTalking: {
      const double a = active_arm ? 1.0 : 0.5;
      out.wrist = shoulder + Vec3{-sx * 0.05 * L + a * 0.06 * L * std::sin(2 * kPi * f1 * t + ph),
                                  -0.6 * L + a * 0.07 * L * std::sin(2 * kPi * f2 * t),
                                  0.35 * L + a * 0.05 * L * std::cos(2 * kPi * f1 * 0.8 * t)};
      out.finger_direction = Vec3{-sx * 0.3, 0.2, 1}.normalized();
      out.palm_normal = Vec3{-sx * 0.3, 1, 0}.normalized();
      out.shape = HandShape::kOpen;
      break;
    }
    case NullActivity::kWavingToSomeoneElse: {
      if (!active_arm) return false;
      const double wave = std::sin(2 * kPi * 2.4 * t);
      out.wrist = shoulder + Vec3{sx * (0.45 + 0.12 * wave) * L, 0.55 * L, 0.1 * L};
      out.finger_direction = Vec3{sx * 0.25 * wave, 1, 0}.normalized();
      out.palm_normal = {sx, 0, 0};  // waves towards someone at the side, not the camera
      out.pole = {sx, -1, 0};
      break;
    }
    default:
      return false;
  }
  out.palm_normal = orthonormalized(out.palm_normal, out.finger_direction);
  return true;
}

// A sinusoidal gait: hips and knees swing, arms counter-swing. Root advances along +z.
void apply_gait(const Skeleton& s, double speed_mps, double t, BodyPose& pose, Vec3& root) {
  const double stride_m = 0.41 * s.height_m * 1.6;  // two steps
  const double cadence_hz = speed_mps / stride_m;
  const double phase = 2 * kPi * cadence_hz * t;
  root = {0, 0, speed_mps * t};
  for (Side side : {Side::kLeft, Side::kRight}) {
    const double sx = lateral_sign(side);
    const double leg_phase = phase + (side == Side::kLeft ? 0 : kPi);
    const double thigh_angle = 0.4 * std::sin(leg_phase);
    const double knee_bend = 0.6 * std::max(0.0, std::sin(leg_phase + 1.2));
    const Joint hip = side == Side::kLeft ? kHipL : kHipR;
    const Joint knee = side == Side::kLeft ? kKneeL : kKneeR;
    const Joint ankle = side == Side::kLeft ? kAnkleL : kAnkleR;
    const Joint toe = side == Side::kLeft ? kToeL : kToeR;
    const Vec3 h = pose.joints[hip];
    pose.joints[knee] = h + s.thigh_m * Vec3{0, -std::cos(thigh_angle), std::sin(thigh_angle)};
    const double shin_angle = thigh_angle - knee_bend;
    pose.joints[ankle] =
        pose.joints[knee] + s.shin_m * Vec3{0, -std::cos(shin_angle), std::sin(shin_angle)};
    pose.joints[toe] = pose.joints[ankle] + Vec3{sx * 0.01, -0.03, s.foot_m * 0.8};
    // Arms swing opposite to the leg on the same side.
    const double arm_angle = -0.35 * std::sin(leg_phase);
    const Vec3 shoulder = pose.joints[shoulder_joint(side)];
    const Vec3 target = shoulder + s.arm_reach_m() * 0.97 *
                                       Vec3{sx * 0.05, -std::cos(arm_angle), std::sin(arm_angle)};
    const auto arm = solve_two_bone(shoulder, target, s.upper_arm_m, s.forearm_m, {0, 0, -1});
    pose.joints[elbow_joint(side)] = arm.elbow;
    pose.joints[wrist_joint(side)] = arm.wrist;
  }
  // The body bobs twice per stride.
  const double bob = 0.02 * std::cos(2 * phase);
  for (int j = 0; j < kJointCount; ++j) {
    if (j == kAnkleL || j == kAnkleR || j == kToeL || j == kToeR || j == kKneeL || j == kKneeR)
      continue;
    pose.joints[j].y() += bob;
  }
}

}  // namespace

ActorPose GestureMotion::at(double t) const {
  ActorPose out;
  BodyPose& pose = out.body;
  pose = rest_;
  const Skeleton& s = skeleton_;

  // Idle motion moves everything above the hips; the weight shift moves the pelvis too.
  const IdleOffsets idle = idle_offsets(style_, t);
  for (int j = 0; j < kJointCount; ++j) {
    const bool lower = j == kHipL || j == kHipR || j == kKneeL || j == kKneeR || j == kAnkleL ||
                       j == kAnkleR || j == kToeL || j == kToeR;
    if (lower) {
      if (j == kHipL || j == kHipR) pose.joints[j].x() += idle.pelvis_shift;
      continue;
    }
    pose.joints[j] += idle.upper_body + Vec3{idle.pelvis_shift, 0, 0};
    if (j == kChest || j == kNeck || j == kHead || j == kShoulderL || j == kShoulderR) {
      pose.joints[j].y() += idle.chest_rise;
    }
  }
  pose.head_yaw_rad = idle.head_yaw;

  if (gesture_ == Gesture::kNull && style_.null_activity == NullActivity::kWalkingAcross) {
    apply_gait(s, style_.walking_speed_mps, t, pose, out.root_offset);
    return out;
  }
  if (gesture_ == Gesture::kNull && style_.null_activity == NullActivity::kLookingAround) {
    pose.head_yaw_rad = 0.9 * std::sin(2 * kPi * 0.25 * t + 0.3 * style_.amplitude);
  }

  for (Side side : {Side::kLeft, Side::kRight}) {
    ArmTarget target;
    double weight = 0.0;
    if (gesture_ == Gesture::kNull) {
      if (!null_arm_target(style_, s, pose, side, t, target)) continue;
      weight = smoothstep(t / 0.5);  // settle into the activity over the first half second
    } else {
      if (side != style_.arm) continue;
      weight = envelope(timing_, t);
      if (weight <= 0.0) continue;
      const double tau = std::max(0.0, t - timing_.active_start_s) * style_.speed;
      target = active_target(gesture_, style_, s, pose, tau);
    }
    const Joint shoulder = shoulder_joint(side);
    const Vec3 rest_wrist = pose.joints[wrist_joint(side)];
    const Vec3 wrist = rest_wrist + (target.wrist - rest_wrist) * weight;
    const Vec3 pole = Vec3{0, 0, -1} * (1 - weight) + target.pole.normalized() * weight;
    const auto arm = solve_two_bone(pose.joints[shoulder], wrist, s.upper_arm_m, s.forearm_m, pole);
    pose.joints[elbow_joint(side)] = arm.elbow;
    pose.joints[wrist_joint(side)] = arm.wrist;
    HandPose& hand = pose.hand(side);
    hand.finger_direction = nlerp(hand.finger_direction, target.finger_direction, weight);
    hand.palm_normal =
        orthonormalized(nlerp(hand.palm_normal, target.palm_normal, weight), hand.finger_direction);
    if (weight > 0.5) {
      hand.shape = target.shape;
      hand.flex = target.flex;
    }
  }
  return out;
}

void SequenceMotion::append(double start_s, std::shared_ptr<const Motion> motion) {
  parts_.push_back({start_s, std::move(motion)});
}

ActorPose SequenceMotion::at(double t_s) const {
  const Part* active = parts_.empty() ? nullptr : &parts_.front();
  for (const Part& part : parts_) {
    if (part.start_s <= t_s) active = &part;
  }
  if (active == nullptr) return {};
  return active->motion->at(t_s - active->start_s);
}

}  // namespace digfleet::synth
