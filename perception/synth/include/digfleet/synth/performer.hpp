#pragma once
// The synthetic performer: traits fixed by a performer id, the skeleton they imply, and the body
// pose type that motions produce and the renderer draws.
//
// Body frame (metres): origin on the floor under the pelvis, +y up, +z the direction the
// performer faces, +x the performer's LEFT (right-handed: x = y cross z).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>

namespace digfleet::synth {

using Vec3 = Eigen::Vector3d;

enum class Side : int { kLeft = 0, kRight = 1 };
// +1 for the left side (+x), -1 for the right side.
constexpr double lateral_sign(Side side) {
  return side == Side::kLeft ? 1.0 : -1.0;
}
constexpr Side opposite(Side side) {
  return side == Side::kLeft ? Side::kRight : Side::kLeft;
}
std::string_view side_name(Side side);  // "left" / "right"

// Linear RGB in [0, 1].
struct Rgb {
  float r = 0.f, g = 0.f, b = 0.f;
};

enum class ClothingPattern { kPlain, kStripes, kChecks, kSpeckle };

struct PerformerTraits {
  int id = 0;
  double height_m = 1.72;          // floor to top of head, 1.50..1.95
  double shoulder_width_m = 0.41;  // between the shoulder joints' outer edges
  double arm_scale = 1.0;          // arm length relative to the standard proportion
  double leg_scale = 1.0;          // leg length relative to the standard proportion
  double girth = 1.0;              // limb and torso radius scale
  Rgb skin{0.6f, 0.45f, 0.35f};
  Rgb hair{0.1f, 0.07f, 0.05f};
  Rgb top{0.2f, 0.3f, 0.6f};  // shirt or jacket
  Rgb top_secondary{0.8f, 0.8f, 0.8f};
  ClothingPattern top_pattern = ClothingPattern::kPlain;
  double pattern_period_m = 0.08;  // stripe or check period on the top
  Rgb bottom{0.15f, 0.15f, 0.2f};  // trousers or skirt
  Rgb shoes{0.05f, 0.05f, 0.05f};
  Side dominant_arm = Side::kRight;
};

// Deterministic traits for a performer id: the same id always gives the same person.
PerformerTraits performer_traits(int performer_id);

enum Joint : int {
  kPelvis,
  kChest,  // top of the spine, between the shoulders
  kNeck,
  kHead,  // centre of the head
  kShoulderL,
  kElbowL,
  kWristL,
  kShoulderR,
  kElbowR,
  kWristR,
  kHipL,
  kKneeL,
  kAnkleL,
  kToeL,
  kHipR,
  kKneeR,
  kAnkleR,
  kToeR,
  kJointCount
};

// Segment lengths and radii (metres) derived from the traits.
struct Skeleton {
  double height_m = 1.72;
  double pelvis_height_m = 0.0;
  double chest_height_m = 0.0;  // shoulder line
  double neck_length_m = 0.0;
  double head_radius_m = 0.0;
  double shoulder_half_width_m = 0.0;
  double hip_half_width_m = 0.0;
  double upper_arm_m = 0.0;
  double forearm_m = 0.0;
  double hand_m = 0.0;  // wrist to fingertip
  double thigh_m = 0.0;
  double shin_m = 0.0;
  double foot_m = 0.0;
  double limb_radius_scale = 1.0;

  double arm_reach_m() const { return upper_arm_m + forearm_m; }
};

Skeleton make_skeleton(const PerformerTraits& traits);

enum class HandShape { kOpen, kFist, kIndexPointing, kThumbUp, kThumbDown, kFlexing };

struct HandPose {
  Vec3 finger_direction{0, -1, 0};  // wrist towards the extended fingertips (unit)
  Vec3 palm_normal{1, 0, 0};        // the direction the palm faces (unit, orthogonal to fingers)
  HandShape shape = HandShape::kOpen;
  double flex = 0.0;  // finger curl for kFlexing: 0 extended .. 1 curled
};

struct BodyPose {
  std::array<Vec3, kJointCount> joints{};
  std::array<HandPose, 2> hands{};  // indexed by Side
  double head_yaw_rad = 0.0;        // where the face looks, about +y (drawn as the face patch)

  const HandPose& hand(Side side) const { return hands[static_cast<int>(side)]; }
  HandPose& hand(Side side) { return hands[static_cast<int>(side)]; }
};

// Joints of one arm, by side.
Joint shoulder_joint(Side side);
Joint elbow_joint(Side side);
Joint wrist_joint(Side side);

// The standing rest pose: arms hanging, weight even.
BodyPose rest_pose(const Skeleton& skeleton);

// Fingertip of the extended index finger (or the middle of the hand for other shapes), body frame.
Vec3 index_fingertip(const Skeleton& skeleton, const BodyPose& pose, Side side);
// Centre of the palm, body frame.
Vec3 palm_centre(const Skeleton& skeleton, const BodyPose& pose, Side side);

// Analytic two-bone inverse kinematics: the elbow for a shoulder, a wrist target and a pole
// direction the elbow bends towards. An unreachable target is pulled in to full extension;
// returns the wrist actually reached.
struct TwoBoneSolution {
  Vec3 elbow;
  Vec3 wrist;
};
TwoBoneSolution solve_two_bone(const Vec3& shoulder, const Vec3& target, double upper_m,
                               double lower_m, const Vec3& pole);

}  // namespace digfleet::synth
