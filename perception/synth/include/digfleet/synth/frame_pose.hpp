#pragma once
// The ground-truth 2-D pose of a clip's performer: where each joint and index fingertip projects
// in a frame, as an ideal pose estimator would return it. The pose-ceiling experiment
// (bench/pose_ceiling.cpp) classifies these to measure what the generated gestures allow.

#include <Eigen/Core>
#include <array>

#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/synth/clip.hpp"
#include "digfleet/synth/performer.hpp"

namespace digfleet::synth {

// The keypoints are core's PoseKeypoint: the joints in Joint order, then the left and the right
// index fingertip.
static_assert(int{kPoseKeypointCount} == int{kJointCount} + 2 && int{kPoseHead} == int{kHead} &&
              int{kPoseWristR} == int{kWristR} && int{kPoseToeR} == int{kToeR});

struct FramePose {
  std::array<Eigen::Vector2d, kPoseKeypointCount> keypoints_px{};  // image pixels, top-left origin
  std::array<HandShape, 2> hand_shapes{};                          // indexed by Side
  // The performer's standing height projected at the pelvis's depth (pixels): the scale a
  // person detector's box gives.
  double person_height_px = 0;
};

// The pose in frame `frame_index` of a plan (its first frame is 0), seen by the plan's camera
// standing still (a shaking camera's sway of a few pixels is left out). Pure.
FramePose clip_frame_pose(const ClipPlan& plan, int frame_index);

// Every frame's keypoints of every plan, as the dataset's pose tracks (poses.f32): as many frames
// as the longest plan, NaN past a shorter one's end. Pure.
PoseTracks plans_pose_tracks(const std::vector<ClipPlan>& plans);

}  // namespace digfleet::synth
