#pragma once
// Biovision Hierarchy (BVH) motion capture: a loader, forward kinematics, and a Motion that
// retargets the captured movement onto a synthetic performer by bone directions, so that the
// performer keeps their own proportions.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/synth/motion.hpp"

namespace digfleet::synth {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;                  // index into BvhClip::joints; -1 for the root
  Eigen::Vector3d offset{0, 0, 0};  // from the parent joint, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // index of its first value in a frame
  bool has_end_site = false;
  Eigen::Vector3d end_site_offset{0, 0, 0};
};

struct BvhClip {
  std::string source;  // file path or a name, for messages
  std::vector<BvhJoint> joints;
  int channel_count = 0;
  int frame_count = 0;
  double frame_time_s = 0.0;
  std::vector<double> values;  // frame_count x channel_count, row-major

  double duration_s() const { return frame_count * frame_time_s; }
  int find_joint(std::string_view name) const;  // -1 when absent
  // World positions of every joint at a frame (file units).
  std::vector<Eigen::Vector3d> joint_positions(int frame) const;
  // World position of a joint's end site at a frame (file units); its own position if none.
  Eigen::Vector3d end_site_position(int frame, int joint,
                                    const std::vector<Eigen::Vector3d>& positions) const;
};

// Parses BVH text; errors name the source and the line.
Result<BvhClip> parse_bvh(const std::string& text, const std::string& source_name);
Result<BvhClip> load_bvh(const std::filesystem::path& path);

// A BVH clip retargeted onto a performer. Needs a DAZ/CMU-style skeleton (hip, abdomen, chest,
// neck, head, l/rShldr, l/rForeArm, l/rHand, l/rThigh, l/rShin, l/rFoot); the walking direction
// of the capture is turned to the body's +z. Loops past the end of the capture.
class MocapMotion final : public Motion {
 public:
  static Result<std::shared_ptr<MocapMotion>> create(std::shared_ptr<const BvhClip> clip,
                                                     const Skeleton& skeleton,
                                                     double time_offset_s = 0.0);
  ActorPose at(double t_s) const override;
  const BvhClip& clip() const { return *clip_; }

 private:
  MocapMotion() = default;
  struct Frame {
    BodyPose body;
    Vec3 root{0, 0, 0};  // ground displacement since frame 0 (metres, body frame)
  };
  Frame frame(int index) const;

  std::shared_ptr<const BvhClip> clip_;
  Skeleton skeleton_;
  double time_offset_s_ = 0;
  double metres_per_unit_ = 0.0254;
  double heading_rad_ = 0;  // rotation that turns the capture's walking direction to +z
  Vec3 loop_displacement_{0, 0, 0};
  std::vector<int> map_;  // BVH joint indices by role
};

}  // namespace digfleet::synth
