#include "digfleet/synth/performer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "digfleet/core/rng.hpp"

namespace digfleet::synth {
namespace {

Rgb lerp(const Rgb& a, const Rgb& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// Skin tones from very light to very dark (linear RGB), interpolated by a uniform draw.
Rgb skin_tone(double u) {
  constexpr std::array<Rgb, 5> kTones = {Rgb{0.87f, 0.68f, 0.58f}, Rgb{0.76f, 0.55f, 0.42f},
                                         Rgb{0.60f, 0.41f, 0.29f}, Rgb{0.40f, 0.25f, 0.16f},
                                         Rgb{0.20f, 0.12f, 0.08f}};
  const double x = u * (kTones.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(x), kTones.size() - 2);
  return lerp(kTones[i], kTones[i + 1], static_cast<float>(x - i));
}

Rgb random_cloth(Rng& rng) {
  // Saturated or muted colours; some near-black and near-white garments.
  const double kind = rng.uniform();
  if (kind < 0.15) {
    const float v = static_cast<float>(rng.uniform(0.02, 0.08));
    return {v, v, v * 1.1f};
  }
  if (kind < 0.25) {
    const float v = static_cast<float>(rng.uniform(0.6, 0.85));
    return {v, v, v};
  }
  const double hue = rng.uniform(0.0, 6.0);
  const double saturation = rng.uniform(0.3, 0.9);
  const double value = rng.uniform(0.15, 0.7);
  const double c = value * saturation;
  const double x = c * (1 - std::abs(std::fmod(hue, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hue)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  const double m = value - c;
  return {static_cast<float>(r + m), static_cast<float>(g + m), static_cast<float>(b + m)};
}

}  // namespace

std::string_view side_name(Side side) {
  return side == Side::kLeft ? "left" : "right";
}

PerformerTraits performer_traits(int performer_id) {
  Rng rng(derive_seed(0x5EEDull, static_cast<std::uint64_t>(performer_id)));
  PerformerTraits t;
  t.id = performer_id;
  t.height_m = rng.uniform(1.50, 1.95);
  // Shoulder width grows with height, with individual variation (biacromial ~ 0.23 H).
  t.shoulder_width_m = t.height_m * rng.uniform(0.215, 0.255);
  t.arm_scale = rng.uniform(0.95, 1.05);
  t.leg_scale = rng.uniform(0.96, 1.04);
  t.girth = rng.uniform(0.9, 1.3);
  t.skin = skin_tone(rng.uniform());
  const double hair_v = rng.uniform(0.02, 0.5);
  t.hair = rng.bernoulli(0.15) ? Rgb{0.55f, 0.55f, 0.55f}
                               : Rgb{static_cast<float>(hair_v), static_cast<float>(hair_v * 0.75),
                                     static_cast<float>(hair_v * 0.5)};
  t.top = random_cloth(rng);
  t.top_secondary = random_cloth(rng);
  const double pattern = rng.uniform();
  t.top_pattern = pattern < 0.5    ? ClothingPattern::kPlain
                  : pattern < 0.7  ? ClothingPattern::kStripes
                  : pattern < 0.85 ? ClothingPattern::kChecks
                                   : ClothingPattern::kSpeckle;
  t.pattern_period_m = rng.uniform(0.04, 0.14);
  t.bottom = random_cloth(rng);
  t.shoes =
      lerp(Rgb{0.03f, 0.03f, 0.03f}, random_cloth(rng), static_cast<float>(rng.uniform(0, 0.6)));
  t.dominant_arm = rng.bernoulli(0.12) ? Side::kLeft : Side::kRight;  // ~10% are left-handed
  return t;
}

Skeleton make_skeleton(const PerformerTraits& traits) {
  // Proportions as fractions of stature (anthropometric averages, Drillis & Contini).
  const double h = traits.height_m;
  Skeleton s;
  s.height_m = h;
  s.head_radius_m = 0.062 * h;
  s.thigh_m = 0.245 * h * traits.leg_scale;
  s.shin_m = 0.246 * h * traits.leg_scale;
  const double ankle_height = 0.039 * h;
  s.pelvis_height_m = ankle_height + s.shin_m + s.thigh_m + 0.02 * h;
  const double head_centre = h - s.head_radius_m;
  s.neck_length_m = 0.052 * h;
  s.chest_height_m = head_centre - s.head_radius_m - s.neck_length_m + 0.01 * h;
  s.shoulder_half_width_m = 0.5 * traits.shoulder_width_m - 0.03;
  s.hip_half_width_m = 0.05 * h;
  s.upper_arm_m = 0.186 * h * traits.arm_scale;
  s.forearm_m = 0.146 * h * traits.arm_scale;
  s.hand_m = 0.108 * h * traits.arm_scale;
  s.foot_m = 0.14 * h;
  s.limb_radius_scale = traits.girth;
  return s;
}

Joint shoulder_joint(Side side) {
  return side == Side::kLeft ? kShoulderL : kShoulderR;
}
Joint elbow_joint(Side side) {
  return side == Side::kLeft ? kElbowL : kElbowR;
}
Joint wrist_joint(Side side) {
  return side == Side::kLeft ? kWristL : kWristR;
}

TwoBoneSolution solve_two_bone(const Vec3& shoulder, const Vec3& target, double upper_m,
                               double lower_m, const Vec3& pole) {
  Vec3 to_target = target - shoulder;
  double reach = to_target.norm();
  const double max_reach = (upper_m + lower_m) * 0.9999;
  const double min_reach = std::abs(upper_m - lower_m) + 1e-4;
  Vec3 axis = reach > 1e-9 ? Vec3(to_target / reach) : Vec3(0, -1, 0);
  reach = std::clamp(reach, min_reach, max_reach);
  const Vec3 wrist = shoulder + axis * reach;
  // Law of cosines: the angle at the shoulder between the shoulder-wrist line and the upper arm.
  const double cos_alpha = std::clamp(
      (upper_m * upper_m + reach * reach - lower_m * lower_m) / (2 * upper_m * reach), -1.0, 1.0);
  Vec3 bend = pole - axis * pole.dot(axis);
  if (bend.norm() < 1e-9) bend = axis.unitOrthogonal();
  bend.normalize();
  const Vec3 elbow =
      shoulder + upper_m * (cos_alpha * axis + std::sqrt(1 - cos_alpha * cos_alpha) * bend);
  return {elbow, wrist};
}

BodyPose rest_pose(const Skeleton& s) {
  BodyPose pose;
  auto& j = pose.joints;
  j[kPelvis] = {0, s.pelvis_height_m, 0};
  j[kChest] = {0, s.chest_height_m, -0.01};
  j[kNeck] = {0, s.chest_height_m + s.neck_length_m * 0.6, 0.0};
  j[kHead] = {0, s.height_m - s.head_radius_m, 0.015};
  for (Side side : {Side::kLeft, Side::kRight}) {
    const double sx = lateral_sign(side);
    const Vec3 shoulder{sx * s.shoulder_half_width_m, s.chest_height_m - 0.02, -0.01};
    j[shoulder_joint(side)] = shoulder;
    const Vec3 target = shoulder + Vec3{sx * 0.06, -s.arm_reach_m() * 0.97, 0.03};
    const auto arm = solve_two_bone(shoulder, target, s.upper_arm_m, s.forearm_m, {0, 0, -1});
    j[elbow_joint(side)] = arm.elbow;
    j[wrist_joint(side)] = arm.wrist;
    HandPose& hand = pose.hand(side);
    hand.finger_direction = Vec3{sx * 0.1, -1, 0.05}.normalized();
    hand.palm_normal = Vec3{-sx, 0.1, 0}.normalized();  // palms face the thighs
    hand.palm_normal =
        (hand.palm_normal - hand.finger_direction * hand.palm_normal.dot(hand.finger_direction))
            .normalized();
    hand.shape = HandShape::kOpen;
    const Joint hip = side == Side::kLeft ? kHipL : kHipR;
    const Joint knee = side == Side::kLeft ? kKneeL : kKneeR;
    const Joint ankle = side == Side::kLeft ? kAnkleL : kAnkleR;
    const Joint toe = side == Side::kLeft ? kToeL : kToeR;
    j[hip] = {sx * s.hip_half_width_m, s.pelvis_height_m - 0.02 * s.height_m, 0};
    j[knee] = {sx * s.hip_half_width_m * 0.9, j[hip].y() - s.thigh_m, 0.015};
    j[ankle] = {sx * s.hip_half_width_m * 0.95, j[knee].y() - s.shin_m, 0};
    j[toe] = j[ankle] + Vec3{sx * 0.02, -j[ankle].y() + 0.02, s.foot_m * 0.8};
  }
  return pose;
}

Vec3 palm_centre(const Skeleton& s, const BodyPose& pose, Side side) {
  const HandPose& hand = pose.hand(side);
  return pose.joints[wrist_joint(side)] + hand.finger_direction * (0.4 * s.hand_m);
}

Vec3 index_fingertip(const Skeleton& s, const BodyPose& pose, Side side) {
  const HandPose& hand = pose.hand(side);
  if (hand.shape == HandShape::kIndexPointing || hand.shape == HandShape::kOpen) {
    return pose.joints[wrist_joint(side)] + hand.finger_direction * s.hand_m;
  }
  return palm_centre(s, pose, side);
}

}  // namespace digfleet::synth
