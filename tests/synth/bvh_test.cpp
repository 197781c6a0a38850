#include "digfleet/synth/bvh.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace digfleet::synth {
namespace {

const std::filesystem::path kMocap = std::filesystem::path(DIGFLEET_SHARED_DIR) / "data/mocap/cmu";

struct CmuFile {
  const char* name;
  int frames;
};

class CmuWalking : public ::testing::TestWithParam<CmuFile> {};

TEST_P(CmuWalking, LoadsJointsFramesAndFrameTime) {
  auto clip = load_bvh(kMocap / GetParam().name);
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  EXPECT_EQ(clip->joints.size(), 43u);  // ROOT hip + 42 JOINTs (End Sites are not joints)
  EXPECT_EQ(clip->channel_count, 6 + 42 * 3);
  EXPECT_EQ(clip->frame_count, GetParam().frames);
  EXPECT_NEAR(clip->frame_time_s, 0.00833333, 1e-9);
  EXPECT_EQ(clip->joints[0].name, "hip");
  EXPECT_EQ(clip->joints[clip->find_joint("lHand")].parent, clip->find_joint("lForeArm"));
}

TEST_P(CmuWalking, RetargetedWalkKeepsThePerformersBonesAndMovesForward) {
  auto clip = load_bvh(kMocap / GetParam().name);
  ASSERT_TRUE(clip.ok());
  const Skeleton skeleton = make_skeleton(performer_traits(11));
  auto motion =
      MocapMotion::create(std::make_shared<const BvhClip>(std::move(clip).value()), skeleton);
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  const double duration = (*motion)->clip().duration_s();
  const ActorPose start = (*motion)->at(0.0), end = (*motion)->at(duration * 0.95);
  for (double t = 0; t < duration; t += 0.25) {
    const BodyPose p = (*motion)->at(t).body;
    EXPECT_NEAR((p.joints[kElbowL] - p.joints[kShoulderL]).norm(), skeleton.upper_arm_m, 1e-6);
    EXPECT_NEAR((p.joints[kKneeR] - p.joints[kHipR]).norm(), skeleton.thigh_m, 1e-6);
    const double lowest = std::min(p.joints[kToeL].y(), p.joints[kToeR].y());
    EXPECT_NEAR(lowest, 0.01, 1e-6);
  }
  // Walking speed of a person: 0.6 to 2 m/s, along the body's +z after retargeting.
  const double speed = (end.root_offset - start.root_offset).z() / (duration * 0.95);
  EXPECT_GT(speed, 0.6);
  EXPECT_LT(speed, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Cmu, CmuWalking,
                         ::testing::Values(CmuFile{"07_03.bvh", 416}, CmuFile{"08_08.bvh", 284},
                                           CmuFile{"16_15.bvh", 472}),
                         [](const auto& info) {
                           return std::string("subject_") +
                                  std::string(info.param.name).substr(0, 2);
                         });

constexpr const char* kTiny = R"(HIERARCHY
ROOT hip
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 30 0 0 0 0 0 0 0
1 30 0 0 0 0 90 0 0
)";

TEST(BvhParser, ParsesAMinimalFileAndRunsForwardKinematics) {
  auto clip = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  EXPECT_EQ(clip->joints.size(), 2u);
  EXPECT_EQ(clip->frame_count, 2);
  const auto p0 = clip->joint_positions(0);
  EXPECT_NEAR(p0[1].y(), 40.0, 1e-12);
  // Frame 1: the chest rotates 90 degrees about z, which does not move its own origin.
  const auto p1 = clip->joint_positions(1);
  EXPECT_NEAR(p1[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(p1[1].y(), 40.0, 1e-12);
}

TEST(BvhParser, RejectsTruncatedMotionDataNamingTheFile) {
  std::string text = kTiny;
  text = text.substr(0, text.rfind("1 30"));
  auto clip = parse_bvh(text, "cut.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_NE(clip.error().message.find("cut.bvh:"), std::string::npos) << clip.error().message;
  EXPECT_NE(clip.error().message.find("motion data ends after 1 of 2 frames"), std::string::npos)
      << clip.error().message;
}

TEST(BvhParser, RejectsAMissingOffsetWithItsLine) {
  std::string text = kTiny;
  text.replace(text.find("OFFSET 0 10 0"), 13, "FOO 0 10 0");
  auto clip = parse_bvh(text, "bad.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().message, "bad.bvh:8: expected OFFSET in joint 'chest'");
}

TEST(BvhParser, RejectsUnknownChannelsAndGarbage) {
  std::string text = kTiny;
  text.replace(text.find("Zrotation Xrotation Yrotation"), 9, "Wrotation");
  EXPECT_FALSE(parse_bvh(text, "x.bvh").ok());
  EXPECT_FALSE(parse_bvh("not a bvh file", "x.bvh").ok());
  EXPECT_FALSE(parse_bvh("", "x.bvh").ok());
}

TEST(BvhLoader, ReportsAMissingFile) {
  auto clip = load_bvh("/nonexistent/walk.bvh");
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().message, "/nonexistent/walk.bvh: cannot open BVH file");
}

TEST(BvhRetarget, RefusesASkeletonWithoutTheNeededJoints) {
  auto clip = parse_bvh(kTiny, "tiny.bvh");
  ASSERT_TRUE(clip.ok());
  auto motion = MocapMotion::create(std::make_shared<const BvhClip>(*clip),
                                    make_skeleton(performer_traits(1)));
  ASSERT_FALSE(motion.ok());
  EXPECT_EQ(motion.error().message,
            "tiny.bvh: BVH skeleton has no joint 'neck' needed for retargeting");
}

}  // namespace
}  // namespace digfleet::synth
