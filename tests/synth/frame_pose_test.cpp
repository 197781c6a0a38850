#include "digfleet/synth/frame_pose.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/temp_dir.hpp"
#include "digfleet/synth/dataset.hpp"

namespace digfleet::synth {
namespace {

ClipPlan still_camera_plan(int index, Split split = Split::kTest) {
  ClipRequest r;
  r.seed = 5;
  r.index = index;
  r.split = split;
  r.intrinsics.width_px = 320;  // a quarter of the pixels to render, the same 60 degrees
  r.intrinsics.height_px = 240;
  auto plan = plan_clip(r, nullptr);
  EXPECT_TRUE(plan.ok());
  plan->conditions.camera_shake = false;  // the pose is seen by a camera standing still
  return *plan;
}

TEST(FramePose, EveryKeypointLiesInsideTheRenderedPersonsBox) {
  int frames_checked = 0;
  for (int index = 0; index < 26; ++index) {  // every class twice
    const ClipPlan plan = still_camera_plan(index);
    for (const int frame : {0, 42}) {
      const PersonBox box = render_clip_frame(plan, frame).boxes.at(0);
      ASSERT_TRUE(box.visible);
      if (box.clipped) continue;  // a near person's feet or head past the image's edge
      ++frames_checked;
      const FramePose pose = clip_frame_pose(plan, frame);
      for (int k = 0; k < kPoseKeypointCount; ++k) {
        const Eigen::Vector2d& p = pose.keypoints_px[k];
        EXPECT_GE(p.x(), box.x - 1.0) << plan.label << " frame " << frame << " keypoint " << k;
        EXPECT_LE(p.x(), box.x + box.width + 1.0) << plan.label << " keypoint " << k;
        EXPECT_GE(p.y(), box.y - 1.0) << plan.label << " keypoint " << k;
        EXPECT_LE(p.y(), box.y + box.height + 1.0) << plan.label << " keypoint " << k;
      }
    }
  }
  EXPECT_GE(frames_checked, 40);
}

TEST(FramePose, PersonHeightSpansTheHeadToTheAnklesAtThePelvissDepth) {
  const ClipPlan plan = still_camera_plan(12);  // null: standing or another activity
  const FramePose pose = clip_frame_pose(plan, 0);
  const double head_to_ankle_px =
      0.5 * (pose.keypoints_px[kAnkleL].y() + pose.keypoints_px[kAnkleR].y()) -
      pose.keypoints_px[kHead].y();
  // The head's centre is a head radius under the crown and the ankles above the floor.
  EXPECT_GT(head_to_ankle_px, 0.8 * pose.person_height_px);
  EXPECT_LT(head_to_ankle_px, 1.0 * pose.person_height_px);
  const double expected_px =
      plan.request.intrinsics.focal_px() * plan.actor.skeleton.height_m / plan.distance_m;
  EXPECT_NEAR(pose.person_height_px, expected_px, 0.1 * expected_px);
}

TEST(FramePose, TheStaticGesturesHoldTheirHandShapes) {
  const FramePose thumbs_up = clip_frame_pose(still_camera_plan(9), 42);
  const ClipPlan thumbs_up_plan = still_camera_plan(9);
  EXPECT_EQ(thumbs_up.hand_shapes[static_cast<int>(thumbs_up_plan.performing_arm)],
            HandShape::kThumbUp);
  const ClipPlan pointing_plan = still_camera_plan(8);
  EXPECT_EQ(clip_frame_pose(pointing_plan, 42)
                .hand_shapes[static_cast<int>(pointing_plan.performing_arm)],
            HandShape::kIndexPointing);
}

TEST(FramePose, IsAPureFunctionOfThePlanAndTheFrame) {
  const ClipPlan plan = still_camera_plan(5);
  const FramePose a = clip_frame_pose(plan, 17), b = clip_frame_pose(plan, 17);
  for (int k = 0; k < kPoseKeypointCount; ++k) EXPECT_EQ(a.keypoints_px[k], b.keypoints_px[k]);
  EXPECT_NE(clip_frame_pose(plan, 18).keypoints_px[kWristR], a.keypoints_px[kWristR]);
}

TEST(DatasetClipRequest, PlansTheClipThatTheDatasetWrote) {
  testing_support::TempDir dir;
  DatasetOptions o;
  o.out = dir.path() / "set";
  o.clips = 4;
  o.seed = 23;
  o.split = Split::kVal;
  o.frames = 4;
  o.intrinsics.width_px = 160;
  o.intrinsics.height_px = 120;
  ASSERT_TRUE(write_dataset(o).ok());
  std::ifstream manifest(o.out / "manifest.jsonl");
  std::string line;
  int index = 0;
  while (std::getline(manifest, line)) {
    const auto entry = nlohmann::json::parse(line);
    auto plan = plan_clip(dataset_clip_request(o, index), nullptr);
    ASSERT_TRUE(plan.ok());
    EXPECT_EQ(plan->label, entry["label"].get<std::string>());
    EXPECT_NEAR(plan->distance_m, entry["distance_m"].get<double>(), 0.005);  // written to 0.01 m
    EXPECT_EQ(plan->activity, entry["activity"].get<std::string>());
    EXPECT_EQ(plan->actor.traits.id, entry["performer"].get<int>());
    ++index;
  }
  EXPECT_EQ(index, 4);
}

DatasetOptions tiny_dataset(const std::filesystem::path& out) {
  DatasetOptions o;
  o.out = out;
  o.clips = 3;
  o.seed = 31;
  o.frames = 5;
  o.intrinsics.width_px = 160;
  o.intrinsics.height_px = 120;
  return o;
}

TEST(DatasetPoses, TheDatasetsPoseTracksAreItsClipsFramePoses) {
  testing_support::TempDir dir;
  const DatasetOptions o = tiny_dataset(dir.path() / "set");
  ASSERT_TRUE(write_dataset(o).ok());
  auto tracks = read_pose_tracks(o.out / "poses.f32");
  ASSERT_TRUE(tracks.ok()) << tracks.error().message;
  ASSERT_EQ(tracks->clips, 3);
  ASSERT_EQ(tracks->frames, 5);
  auto plan = plan_clip(dataset_clip_request(o, 2), nullptr);
  ASSERT_TRUE(plan.ok());
  const FramePose pose = clip_frame_pose(*plan, 4);
  for (int k = 0; k < kPoseKeypointCount; ++k) {
    EXPECT_EQ(tracks->xy[tracks->offset(2, 4, k)], static_cast<float>(pose.keypoints_px[k].x()));
    EXPECT_EQ(tracks->xy[tracks->offset(2, 4, k) + 1],
              static_cast<float>(pose.keypoints_px[k].y()));
  }
}

TEST(DatasetPoses, WrittenAgainForTheSameOptionsTheyAreTheSameBytes) {
  testing_support::TempDir dir;
  const DatasetOptions o = tiny_dataset(dir.path() / "set");
  ASSERT_TRUE(write_dataset(o).ok());
  std::filesystem::rename(o.out / "poses.f32", dir.path() / "first.f32");
  ASSERT_TRUE(write_dataset_poses(o).ok());
  auto first = read_pose_tracks(dir.path() / "first.f32");
  auto again = read_pose_tracks(o.out / "poses.f32");
  ASSERT_TRUE(first.ok() && again.ok());
  ASSERT_EQ(first->xy.size(), again->xy.size());
  EXPECT_EQ(std::memcmp(first->xy.data(), again->xy.data(), first->xy.size() * sizeof(float)), 0);
}

TEST(DatasetPoses, OptionsThatPlanOtherClipsThanTheManifestsAreAnErrorNamingTheLine) {
  testing_support::TempDir dir;
  DatasetOptions o = tiny_dataset(dir.path() / "set");
  ASSERT_TRUE(write_dataset(o).ok());
  o.seed = 32;
  const Status status = write_dataset_poses(o);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find((o.out / "manifest.jsonl").string() +
                                        ":1: the clip is "
                                        "not the one these options plan"),
            std::string::npos)
      << status.error().message;
  o.seed = 31;
  o.clips = 4;
  const Status count = write_dataset_poses(o);
  ASSERT_FALSE(count.ok());
  EXPECT_EQ(count.error().message, (o.out / "manifest.jsonl").string() + ": 3 clips, --clips 4");
}

}  // namespace
}  // namespace digfleet::synth
