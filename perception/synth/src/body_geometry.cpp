#include "body_geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace digfleet::synth {
namespace {

Eigen::Matrix3d yaw_matrix(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitY()).matrix();
}

Primitive capsule(const Vec3& a, const Vec3& b, double ra, double rb, const Rgb& colour) {
  Primitive p;
  p.a = a, p.b = b, p.ra = ra, p.rb = rb, p.albedo = colour, p.secondary = colour;
  p.y_a = a.y(), p.y_b = b.y();
  return p;
}

// Fingers and thumb for a hand shape, in the body frame.
void add_hand(std::vector<Primitive>& out, const Skeleton& s, const BodyPose& pose, Side side,
              const Rgb& skin) {
  const HandPose& hand = pose.hand(side);
  const Vec3 wrist = pose.joints[wrist_joint(side)];
  const Vec3 f = hand.finger_direction;
  const Vec3 n = hand.palm_normal;
  // Towards the thumb: for a right hand with the palm forward and fingers up, the thumb is medial.
  const Vec3 thumb_side = (side == Side::kRight ? f.cross(n) : n.cross(f)).normalized();
  const double k = s.hand_m / 0.185;  // hand scale relative to a 0.185 m adult hand
  const Vec3 knuckles = wrist + f * (0.45 * s.hand_m);
  out.push_back(
      capsule(wrist + f * 0.01, knuckles - f * 0.012, 0.026 * k, 0.03 * k, skin));  // palm
  const double finger_r = 0.0085 * k;
  const double finger_len = 0.55 * s.hand_m;
  auto curled_fist = [&] {
    out.push_back(capsule(knuckles + n * 0.012, knuckles + n * 0.02, 0.03 * k, 0.028 * k, skin));
  };
  auto finger = [&](double offset, double flex) {
    const Vec3 base = knuckles + thumb_side * offset;
    const double angle = flex * 1.45;  // radians per joint
    const Vec3 d1 = (f * std::cos(angle) + n * std::sin(angle)).normalized();
    const Vec3 d2 = (f * std::cos(2 * angle) + n * std::sin(2 * angle)).normalized();
    const Vec3 mid = base + d1 * (finger_len * 0.55);
    out.push_back(capsule(base, mid, finger_r, finger_r * 0.95, skin));
    out.push_back(
        capsule(mid, mid + d2 * (finger_len * 0.45), finger_r * 0.95, finger_r * 0.8, skin));
  };
  auto thumb = [&](const Vec3& direction) {
    const Vec3 base = wrist + f * (0.2 * s.hand_m) + thumb_side * (0.022 * k);
    out.push_back(
        capsule(base, base + direction.normalized() * (0.06 * k), 0.011 * k, 0.009 * k, skin));
  };
  const std::array<double, 4> offsets = {0.022 * k, 0.007 * k, -0.008 * k,
                                         -0.022 * k};  // index..little
  switch (hand.shape) {
    case HandShape::kOpen:
      for (double o : offsets) finger(o, 0.05);
      thumb(f * 0.5 + thumb_side * 0.8);
      break;
    case HandShape::kFlexing:
      for (double o : offsets) finger(o, hand.flex);
      thumb(f * 0.6 + thumb_side * 0.6);
      break;
    case HandShape::kFist:
      curled_fist();
      thumb(f * 0.7 + n * 0.5);
      break;
    case HandShape::kIndexPointing:
      curled_fist();
      finger(offsets[0], 0.0);
      thumb(f * 0.5 + n * 0.6);
      break;
    case HandShape::kThumbUp:
    case HandShape::kThumbDown:
      curled_fist();
      thumb(Vec3{0, hand.shape == HandShape::kThumbUp ? 1.0 : -1.0, 0});
      break;
  }
}

}  // namespace

Vec3 actor_world_point(const Actor& actor, const ActorPose& pose, const Vec3& body_point) {
  const Eigen::Matrix3d placement = yaw_matrix(actor.placement.yaw_rad);
  const Eigen::Matrix3d extra = yaw_matrix(pose.root_yaw_rad);
  return actor.placement.position + placement * (pose.root_offset + extra * body_point);
}

std::vector<Primitive> actor_primitives(const Actor& actor, const ActorPose& pose) {
  const Skeleton& s = actor.skeleton;
  const PerformerTraits& t = actor.traits;
  const BodyPose& body = pose.body;
  const auto& j = body.joints;
  const double g = s.limb_radius_scale;
  std::vector<Primitive> local;
  local.reserve(48);
  // Torso: three capsules side by side give a flat chest rather than a barrel.
  const Vec3 pelvis = j[kPelvis];
  const Vec3 chest = j[kChest];
  const double torso_r = 0.095 * g;
  for (double lateral : {-1.0, 0.0, 1.0}) {
    const double sw = s.shoulder_half_width_m - torso_r * 0.6;
    const Vec3 top =
        chest + Vec3{lateral * sw * 0.85, -0.04, 0} + (j[kShoulderL] - j[kShoulderR]) * 0.0;
    const Vec3 bottom = pelvis + Vec3{lateral * s.hip_half_width_m * 1.0, 0.05, 0};
    Primitive p = capsule(bottom, top, torso_r * (lateral == 0 ? 1.05 : 0.95),
                          torso_r * (lateral == 0 ? 1.1 : 1.0), t.top);
    p.secondary = t.top_secondary, p.pattern = t.top_pattern, p.period_m = t.pattern_period_m;
    local.push_back(p);
  }
  // Shoulder girdle.
  {
    Primitive p = capsule(j[kShoulderL], j[kShoulderR], 0.055 * g, 0.055 * g, t.top);
    p.secondary = t.top_secondary, p.pattern = t.top_pattern, p.period_m = t.pattern_period_m;
    local.push_back(p);
  }
  local.push_back(capsule(j[kHipL] + Vec3{0, 0.04, 0}, j[kHipR] + Vec3{0, 0.04, 0}, 0.1 * g,
                          0.1 * g, t.bottom));
  // Neck and head; hair covers the back and top of the head, so facing shows.
  const Vec3 head = j[kHead];
  local.push_back(
      capsule(j[kNeck], head - Vec3{0, s.head_radius_m * 0.6, 0}, 0.045 * g, 0.042 * g, t.skin));
  local.push_back(capsule(head - Vec3{0, s.head_radius_m * 0.15, 0},
                          head + Vec3{0, s.head_radius_m * 0.1, 0}, s.head_radius_m * 0.9,
                          s.head_radius_m * 0.92, t.skin));
  const Vec3 face{std::sin(body.head_yaw_rad), 0, std::cos(body.head_yaw_rad)};
  local.push_back(
      capsule(head - face * (s.head_radius_m * 0.22) + Vec3{0, s.head_radius_m * 0.2, 0},
              head - face * (s.head_radius_m * 0.3) + Vec3{0, s.head_radius_m * 0.05, 0},
              s.head_radius_m * 0.95, s.head_radius_m * 0.9, t.hair));
  for (Side side : {Side::kLeft, Side::kRight}) {
    const Vec3 shoulder = j[shoulder_joint(side)], elbow = j[elbow_joint(side)],
               wrist = j[wrist_joint(side)];
    local.push_back(capsule(shoulder, elbow, 0.055 * g, 0.044 * g, t.top));
    local.push_back(capsule(elbow, wrist, 0.042 * g, 0.032 * g, t.id % 3 == 0 ? t.skin : t.top));
    add_hand(local, s, body, side, t.skin);
    const Joint hip = side == Side::kLeft ? kHipL : kHipR;
    const Joint knee = side == Side::kLeft ? kKneeL : kKneeR;
    const Joint ankle = side == Side::kLeft ? kAnkleL : kAnkleR;
    const Joint toe = side == Side::kLeft ? kToeL : kToeR;
    local.push_back(capsule(j[hip], j[knee], 0.088 * g, 0.062 * g, t.bottom));
    local.push_back(capsule(j[knee], j[ankle], 0.058 * g, 0.042 * g, t.bottom));
    local.push_back(capsule(j[ankle], j[toe], 0.04, 0.035, t.shoes));
  }
  // To world.
  for (Primitive& p : local) {
    p.a = actor_world_point(actor, pose, p.a);
    p.b = actor_world_point(actor, pose, p.b);
    p.y_a = p.a.y(), p.y_b = p.b.y();
  }
  return local;
}

Primitive prop_primitive(const Vec3& centre, double radius_m, const Rgb& colour) {
  return capsule(centre, centre, radius_m, radius_m, colour);
}

}  // namespace digfleet::synth
