#include "digfleet/synth/frame_pose.hpp"

#include <algorithm>

#include "body_geometry.hpp"
#include "digfleet/synth/camera.hpp"

namespace digfleet::synth {

FramePose clip_frame_pose(const ClipPlan& plan, int frame_index) {
  const Camera camera(plan.request.intrinsics, plan.camera_pose);
  const Actor& actor = plan.actor;
  const double t_s = (plan.first_frame + frame_index) / plan.request.fps;
  const ActorPose pose = actor.motion->at(t_s);
  const auto pixel_of = [&](const Vec3& body_point) {
    return camera.project(camera.to_camera(actor_world_point(actor, pose, body_point)));
  };

  FramePose out;
  for (int j = 0; j < kJointCount; ++j) out.keypoints_px[j] = pixel_of(pose.body.joints[j]);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const int k = kJointCount + static_cast<int>(side);
    out.keypoints_px[k] = pixel_of(index_fingertip(actor.skeleton, pose.body, side));
    out.hand_shapes[static_cast<int>(side)] = pose.body.hand(side).shape;
  }
  const double pelvis_depth_m =
      camera.to_camera(actor_world_point(actor, pose, pose.body.joints[kPelvis])).z();
  out.person_height_px =
      pinhole_height_px(camera.focal_px(), actor.skeleton.height_m, pelvis_depth_m);
  return out;
}

PoseTracks plans_pose_tracks(const std::vector<ClipPlan>& plans) {
  int frames = 0;
  for (const ClipPlan& plan : plans) frames = std::max(frames, plan.frames);
  PoseTracks tracks = PoseTracks::absent(static_cast<int>(plans.size()), frames);
  for (int c = 0; c < tracks.clips; ++c) {
    const ClipPlan& plan = plans[static_cast<std::size_t>(c)];
    for (int f = 0; f < plan.frames; ++f) {
      const FramePose pose = clip_frame_pose(plan, f);
      for (int k = 0; k < kPoseKeypointCount; ++k) {
        const std::size_t at = tracks.offset(c, f, k);
        tracks.xy[at] = static_cast<float>(pose.keypoints_px[k].x());
        tracks.xy[at + 1] = static_cast<float>(pose.keypoints_px[k].y());
      }
    }
  }
  return tracks;
}

}  // namespace digfleet::synth
