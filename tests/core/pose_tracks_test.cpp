#include "digfleet/core/pose_tracks.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../support/temp_dir.hpp"

namespace digfleet {
namespace {

TEST(PoseTracks, WriteThenReadGivesTheSameTracks) {
  testing_support::TempDir dir;
  PoseTracks tracks = PoseTracks::absent(2, 3);
  for (std::size_t i = 0; i < tracks.xy.size() - 6; ++i) tracks.xy[i] = 0.5f * float(i);
  ASSERT_TRUE(write_pose_tracks(dir.path() / "poses.f32", tracks).ok());
  auto read = read_pose_tracks(dir.path() / "poses.f32");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->clips, 2);
  EXPECT_EQ(read->frames, 3);
  EXPECT_EQ(read->keypoints, kPoseKeypointCount);
  ASSERT_EQ(read->xy.size(), tracks.xy.size());
  for (std::size_t i = 0; i < tracks.xy.size() - 6; ++i) EXPECT_EQ(read->xy[i], tracks.xy[i]);
  EXPECT_TRUE(std::isnan(read->xy.back()));
  EXPECT_EQ(tracks.offset(1, 2, kPoseFingertipR), tracks.xy.size() - 2);
}

TEST(PoseTracks, ATruncatedOrForeignFileIsAnErrorNamingIt) {
  testing_support::TempDir dir;
  const auto file = dir.path() / "poses.f32";
  ASSERT_TRUE(write_pose_tracks(file, PoseTracks::absent(4, 2)).ok());
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 4);
  auto truncated = read_pose_tracks(file);
  ASSERT_FALSE(truncated.ok());
  EXPECT_EQ(truncated.error().message, file.string() + ": truncated or overlong pose tracks");
  { std::ofstream(file, std::ios::trunc) << "not a pose file at all"; }
  auto foreign = read_pose_tracks(file);
  ASSERT_FALSE(foreign.ok());
  EXPECT_EQ(foreign.error().message, file.string() + ": not a DiG-Fleet pose tracks file");
  EXPECT_FALSE(read_pose_tracks(dir.path() / "missing.f32").ok());
}

TEST(PoseTracks, AMirrorSwapsEveryLeftKeypointWithItsRightOne) {
  for (int k = 0; k < kPoseKeypointCount; ++k)
    EXPECT_EQ(mirrored_keypoint(mirrored_keypoint(k)), k);
  EXPECT_EQ(mirrored_keypoint(kPoseWristL), kPoseWristR);
  EXPECT_EQ(mirrored_keypoint(kPoseFingertipR), kPoseFingertipL);
  EXPECT_EQ(mirrored_keypoint(kPoseHead), kPoseHead);
  EXPECT_EQ(mirrored_keypoint(kPosePelvis), kPosePelvis);
  int moved = 0;
  for (int k = 0; k < kPoseKeypointCount; ++k) moved += mirrored_keypoint(k) != k ? 1 : 0;
  EXPECT_EQ(moved, 16);
}

}  // namespace
}  // namespace digfleet
