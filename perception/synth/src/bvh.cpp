#include "digfleet/synth/bvh.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace digfleet::synth {
namespace {

// Tokenizer that remembers line numbers for error messages.
class Tokens {
 public:
  Tokens(const std::string& text, std::string source) : source_(std::move(source)) {
    std::istringstream in(text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::istringstream words(line);
      std::string word;
      while (words >> word) tokens_.push_back({word, number});
    }
  }
  bool done() const { return next_ >= tokens_.size(); }
  const std::string& peek() const { return done() ? empty_ : tokens_[next_].text; }
  int line() const {
    return done() ? (tokens_.empty() ? 0 : tokens_.back().line) : tokens_[next_].line;
  }
  std::string take() { return done() ? std::string{} : tokens_[next_++].text; }
  Error error(const std::string& what) const {
    return Error{source_ + ":" + std::to_string(line()) + ": " + what};
  }
  bool number(double& out) {
    const std::string word = take();
    char* end = nullptr;
    out = std::strtod(word.c_str(), &end);
    return !word.empty() && end == word.c_str() + word.size() && std::isfinite(out);
  }

 private:
  struct Token {
    std::string text;
    int line;
  };
  std::string source_;
  std::vector<Token> tokens_;
  std::size_t next_ = 0;
  std::string empty_;
};

Result<BvhChannel> parse_channel(const std::string& name) {
  if (name == "Xposition") return BvhChannel::kXposition;
  if (name == "Yposition") return BvhChannel::kYposition;
  if (name == "Zposition") return BvhChannel::kZposition;
  if (name == "Xrotation") return BvhChannel::kXrotation;
  if (name == "Yrotation") return BvhChannel::kYrotation;
  if (name == "Zrotation") return BvhChannel::kZrotation;
  return Error{"unknown channel '" + name + "'"};
}

Status parse_joint(Tokens& tokens, BvhClip& clip, int parent) {
  const std::string name = tokens.take();
  if (name.empty() || name == "{") return tokens.error("joint without a name");
  if (tokens.take() != "{") return tokens.error("expected '{' after joint '" + name + "'");
  BvhJoint joint;
  joint.name = name;
  joint.parent = parent;
  if (tokens.take() != "OFFSET") return tokens.error("expected OFFSET in joint '" + name + "'");
  for (int axis = 0; axis < 3; ++axis) {
    if (!tokens.number(joint.offset[axis]))
      return tokens.error("bad OFFSET value in '" + name + "'");
  }
  if (tokens.take() != "CHANNELS") return tokens.error("expected CHANNELS in joint '" + name + "'");
  double count = 0;
  if (!tokens.number(count) || count < 0 || count > 6 || count != std::floor(count)) {
    return tokens.error("bad channel count in joint '" + name + "'");
  }
  for (int c = 0; c < static_cast<int>(count); ++c) {
    const int line = tokens.line();
    auto channel = parse_channel(tokens.take());
    if (!channel)
      return tokens.error(channel.error().message + " (line " + std::to_string(line) + ")");
    joint.channels.push_back(*channel);
  }
  joint.first_channel = clip.channel_count;
  clip.channel_count += static_cast<int>(joint.channels.size());
  const int index = static_cast<int>(clip.joints.size());
  clip.joints.push_back(joint);
  while (true) {
    const std::string word = tokens.take();
    if (word == "}") return Status::success();
    if (word == "JOINT") {
      if (Status status = parse_joint(tokens, clip, index); !status) return status;
    } else if (word == "End") {
      if (tokens.take() != "Site" || tokens.take() != "{" || tokens.take() != "OFFSET") {
        return tokens.error("malformed End Site in joint '" + name + "'");
      }
      Eigen::Vector3d end;
      for (int axis = 0; axis < 3; ++axis) {
        if (!tokens.number(end[axis])) return tokens.error("bad End Site OFFSET in '" + name + "'");
      }
      if (tokens.take() != "}")
        return tokens.error("expected '}' after End Site in '" + name + "'");
      clip.joints[index].has_end_site = true;
      clip.joints[index].end_site_offset = end;
    } else if (word.empty()) {
      return tokens.error("unexpected end of file inside joint '" + name + "'");
    } else {
      return tokens.error("unexpected '" + word + "' in joint '" + name + "'");
    }
  }
}

Eigen::Matrix3d axis_rotation(BvhChannel channel, double degrees) {
  const double radians = degrees * std::numbers::pi / 180.0;
  switch (channel) {
    case BvhChannel::kXrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitX()).matrix();
    case BvhChannel::kYrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitY()).matrix();
    case BvhChannel::kZrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitZ()).matrix();
    default:
      return Eigen::Matrix3d::Identity();
  }
}

}  // namespace

Result<BvhClip> parse_bvh(const std::string& text, const std::string& source_name) {
  Tokens tokens(text, source_name);
  BvhClip clip;
  clip.source = source_name;
  if (tokens.take() != "HIERARCHY") return tokens.error("expected HIERARCHY at the start");
  if (tokens.take() != "ROOT") return tokens.error("expected ROOT");
  if (Status status = parse_joint(tokens, clip, -1); !status) return status.error();
  if (tokens.take() != "MOTION") return tokens.error("expected MOTION after the hierarchy");
  double frames = 0;
  if (tokens.take() != "Frames:" || !tokens.number(frames) || frames < 1 ||
      frames != std::floor(frames)) {
    return tokens.error("expected 'Frames: N' with N >= 1");
  }
  if (tokens.take() != "Frame" || tokens.take() != "Time:" || !tokens.number(clip.frame_time_s) ||
      clip.frame_time_s <= 0) {
    return tokens.error("expected 'Frame Time: T' with T > 0");
  }
  clip.frame_count = static_cast<int>(frames);
  clip.values.resize(static_cast<std::size_t>(clip.frame_count) * clip.channel_count);
  for (std::size_t i = 0; i < clip.values.size(); ++i) {
    if (tokens.done()) {
      return tokens.error("motion data ends after " + std::to_string(i / clip.channel_count) +
                          " of " + std::to_string(clip.frame_count) + " frames");
    }
    if (!tokens.number(clip.values[i])) return tokens.error("non-numeric motion value");
  }
  if (!tokens.done()) return tokens.error("more motion values than Frames x channels");
  return clip;
}

Result<BvhClip> load_bvh(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open BVH file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_bvh(text.str(), path.string());
}

int BvhClip::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<Eigen::Vector3d> BvhClip::joint_positions(int frame) const {
  std::vector<Eigen::Vector3d> positions(joints.size());
  std::vector<Eigen::Matrix3d> rotations(joints.size());
  const double* row = values.data() + static_cast<std::size_t>(frame) * channel_count;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const BvhJoint& joint = joints[i];
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = row[joint.first_channel + c];
      switch (joint.channels[c]) {
        case BvhChannel::kXposition:
          translation.x() += v;
          break;
        case BvhChannel::kYposition:
          translation.y() += v;
          break;
        case BvhChannel::kZposition:
          translation.z() += v;
          break;
        default:
          local = local * axis_rotation(joint.channels[c], v);
          break;
      }
    }
    if (joint.parent < 0) {
      positions[i] = translation;
      rotations[i] = local;
    } else {
      positions[i] = positions[joint.parent] + rotations[joint.parent] * translation;
      rotations[i] = rotations[joint.parent] * local;
    }
  }
  return positions;
}

Eigen::Vector3d BvhClip::end_site_position(int frame, int joint,
                                           const std::vector<Eigen::Vector3d>& positions) const {
  (void)frame;
  const BvhJoint& j = joints[joint];
  if (!j.has_end_site || j.parent < 0) return positions[joint];
  // Approximation: the end site continues the joint's own bone direction by its offset length.
  const Eigen::Vector3d bone = positions[joint] - positions[j.parent];
  return positions[joint] + bone.normalized() * j.end_site_offset.norm();
}

// ---------------------------------------------------------------------------------------------
// Retargeting

namespace {
enum Role {
  kHip,
  kChestRole,
  kNeckRole,
  kHeadRole,
  kLShldr,
  kLForeArm,
  kLHand,
  kLMid,
  kRShldr,
  kRForeArm,
  kRHand,
  kRMid,
  kLThigh,
  kLShin,
  kLFoot,
  kRThigh,
  kRShin,
  kRFoot,
  kRoleCount
};
constexpr std::array<std::string_view, kRoleCount> kRoleNames = {
    "hip",      "chest", "neck",  "head",   "lShldr", "lForeArm", "lHand",  "lMid1", "rShldr",
    "rForeArm", "rHand", "rMid1", "lThigh", "lShin",  "lFoot",    "rThigh", "rShin", "rFoot"};
}  // namespace

Result<std::shared_ptr<MocapMotion>> MocapMotion::create(std::shared_ptr<const BvhClip> clip,
                                                         const Skeleton& skeleton,
                                                         double time_offset_s) {
  std::shared_ptr<MocapMotion> motion(new MocapMotion());
  motion->map_.resize(kRoleCount);
  for (int role = 0; role < kRoleCount; ++role) {
    motion->map_[role] = clip->find_joint(kRoleNames[role]);
    if (motion->map_[role] < 0) {
      return Error{clip->source + ": BVH skeleton has no joint '" + std::string(kRoleNames[role]) +
                   "' needed for retargeting"};
    }
  }
  motion->clip_ = std::move(clip);
  motion->skeleton_ = skeleton;
  motion->time_offset_s_ = time_offset_s;
  const BvhClip& c = *motion->clip_;
  const auto first = c.joint_positions(0);
  const auto last = c.joint_positions(c.frame_count - 1);
  // Scale the capture's leg length (hip height) to the performer's.
  const double capture_leg = (first[motion->map_[kLThigh]] - first[motion->map_[kLShin]]).norm() +
                             (first[motion->map_[kLShin]] - first[motion->map_[kLFoot]]).norm();
  motion->metres_per_unit_ = (skeleton.thigh_m + skeleton.shin_m) / std::max(capture_leg, 1e-6);
  const Eigen::Vector3d travel = last[motion->map_[kHip]] - first[motion->map_[kHip]];
  motion->heading_rad_ = std::atan2(travel.x(), travel.z());
  motion->loop_displacement_ = motion->frame(c.frame_count - 1).root;
  return motion;
}

MocapMotion::Frame MocapMotion::frame(int index) const {
  const BvhClip& c = *clip_;
  const auto p = c.joint_positions(index);
  const auto origin = c.joint_positions(0)[map_[kHip]];
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(-heading_rad_, Eigen::Vector3d::UnitY()).matrix();
  const double k = metres_per_unit_;
  auto at = [&](int role) { return Vec3(turn * p[map_[role]] * k); };
  auto dir = [&](int from, int to) {
    Vec3 d = at(to) - at(from);
    return d.norm() > 1e-9 ? Vec3(d.normalized()) : Vec3(0, -1, 0);
  };
  Frame f;
  const Vec3 hip = at(kHip);
  const Vec3 hip_origin = turn * origin * k;
  f.root = {hip.x() - hip_origin.x(), 0, hip.z() - hip_origin.z()};
  const Skeleton& s = skeleton_;
  BodyPose& pose = f.body;
  pose = rest_pose(s);
  auto& j = pose.joints;
  const double hip_height = (at(kHip).y() - std::min(at(kLFoot).y(), at(kRFoot).y())) +
                            (s.pelvis_height_m - s.thigh_m - s.shin_m) * 0.5;
  j[kPelvis] = {0, hip_height, 0};
  // Torso frame from the capture: up along the spine, lateral from right to left shoulder.
  const Vec3 up = dir(kHip, kNeckRole);
  Vec3 lateral = at(kLShldr) - at(kRShldr);
  lateral = (lateral - up * lateral.dot(up)).normalized();
  const Vec3 forward = lateral.cross(up);
  Eigen::Matrix3d torso;
  torso.col(0) = lateral;
  torso.col(1) = up;
  torso.col(2) = forward;
  const BodyPose rest = rest_pose(s);
  const Vec3 rest_pelvis = rest.joints[kPelvis];
  auto torso_point = [&](Joint joint) {
    return Vec3(j[kPelvis] + torso * (rest.joints[joint] - rest_pelvis));
  };
  j[kChest] = torso_point(kChest);
  j[kNeck] = torso_point(kNeck);
  j[kHead] =
      j[kNeck] + dir(kNeckRole, kHeadRole) * (rest.joints[kHead] - rest.joints[kNeck]).norm();
  j[kShoulderL] = torso_point(kShoulderL);
  j[kShoulderR] = torso_point(kShoulderR);
  j[kElbowL] = j[kShoulderL] + dir(kLShldr, kLForeArm) * s.upper_arm_m;
  j[kWristL] = j[kElbowL] + dir(kLForeArm, kLHand) * s.forearm_m;
  j[kElbowR] = j[kShoulderR] + dir(kRShldr, kRForeArm) * s.upper_arm_m;
  j[kWristR] = j[kElbowR] + dir(kRForeArm, kRHand) * s.forearm_m;
  pose.hand(Side::kLeft).finger_direction = dir(kLHand, kLMid);
  pose.hand(Side::kRight).finger_direction = dir(kRHand, kRMid);
  for (Side side : {Side::kLeft, Side::kRight}) {
    HandPose& hand = pose.hand(side);
    Vec3 n = -lateral_sign(side) * lateral;
    hand.palm_normal = (n - hand.finger_direction * n.dot(hand.finger_direction)).normalized();
  }
  // Pelvis frame for the hips; legs by bone directions.
  j[kHipL] = torso_point(kHipL);
  j[kHipR] = torso_point(kHipR);
  j[kKneeL] = j[kHipL] + dir(kLThigh, kLShin) * s.thigh_m;
  j[kAnkleL] = j[kKneeL] + dir(kLShin, kLFoot) * s.shin_m;
  j[kKneeR] = j[kHipR] + dir(kRThigh, kRShin) * s.thigh_m;
  j[kAnkleR] = j[kKneeR] + dir(kRShin, kRFoot) * s.shin_m;
  j[kToeL] = j[kAnkleL] + Vec3{0, -0.03, s.foot_m * 0.8};
  j[kToeR] = j[kAnkleR] + Vec3{0, -0.03, s.foot_m * 0.8};
  // Keep the lower foot on the floor.
  const double floor = std::min(j[kToeL].y(), j[kToeR].y()) - 0.01;
  for (auto& joint : j) joint.y() -= floor;
  return f;
}

ActorPose MocapMotion::at(double t_s) const {
  const BvhClip& c = *clip_;
  const double duration = c.duration_s();
  double t = t_s + time_offset_s_;
  const double loops = std::floor(t / duration);
  t -= loops * duration;
  const double position = t / c.frame_time_s;
  const int i0 = std::clamp(static_cast<int>(position), 0, c.frame_count - 1);
  const int i1 = std::min(i0 + 1, c.frame_count - 1);
  const double w = std::clamp(position - i0, 0.0, 1.0);
  const Frame a = frame(i0);
  const Frame b = frame(i1);
  ActorPose out;
  out.body = a.body;
  for (int j = 0; j < kJointCount; ++j)
    out.body.joints[j] = a.body.joints[j] * (1 - w) + b.body.joints[j] * w;
  out.root_offset = a.root * (1 - w) + b.root * w + loops * loop_displacement_;
  out.root_offset.y() = 0;
  return out;
}

}  // namespace digfleet::synth
