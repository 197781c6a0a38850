#include "digfleet/synth/motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace digfleet::synth {
namespace {

constexpr double kPi = std::numbers::pi;

struct Fixture {
  Skeleton skeleton = make_skeleton(performer_traits(3));
  GestureStyle style;
  Fixture() {
    style.speed = 1.0;
    style.amplitude = 1.0;
    style.repetitions = 3;
    style.start_s = 0.2;
    style.idle_motion = false;
  }
  GestureMotion motion(Gesture g) const { return GestureMotion(skeleton, g, style); }
  // Wrist relative to the performing shoulder.
  Vec3 wrist_rel(const GestureMotion& m, double t) const {
    const BodyPose p = m.at(t).body;
    return p.joints[wrist_joint(style.arm)] - p.joints[shoulder_joint(style.arm)];
  }
};

TEST(TwoBoneIk, ReachesAReachableTargetWithBoneLengthsKept) {
  const Vec3 shoulder{0, 1.4, 0}, target{0.2, 1.1, 0.4};
  const auto s = solve_two_bone(shoulder, target, 0.3, 0.25, {0, -1, -1});
  EXPECT_NEAR((s.wrist - target).norm(), 0.0, 1e-9);
  EXPECT_NEAR((s.elbow - shoulder).norm(), 0.3, 1e-9);
  EXPECT_NEAR((s.wrist - s.elbow).norm(), 0.25, 1e-9);
}

TEST(TwoBoneIk, PullsAnUnreachableTargetToFullExtension) {
  const Vec3 shoulder{0, 0, 0};
  const auto s = solve_two_bone(shoulder, {2, 0, 0}, 0.3, 0.25, {0, -1, 0});
  EXPECT_NEAR(s.wrist.norm(), 0.55, 1e-3);
  EXPECT_NEAR(s.wrist.normalized().x(), 1.0, 1e-9);
}

TEST(GestureKinematics, GoUpRaisesTheHandDuringTheActiveInterval) {
  Fixture f;
  const auto m = f.motion(Gesture::kGoUp);
  const double t0 = m.timing().active_start_s;
  const double period = gesture_period_s(Gesture::kGoUp);
  const double low = f.wrist_rel(m, t0).y();
  const double high = f.wrist_rel(m, t0 + 0.35 * period).y();
  EXPECT_GT(high - low, 0.7 * f.skeleton.arm_reach_m());
  EXPECT_GT(high, 0.4 * f.skeleton.arm_reach_m());  // above the shoulder
}

TEST(GestureKinematics, GoDownLowersTheHandDuringTheActiveInterval) {
  Fixture f;
  const auto m = f.motion(Gesture::kGoDown);
  const double t0 = m.timing().active_start_s;
  const double period = gesture_period_s(Gesture::kGoDown);
  EXPECT_LT(f.wrist_rel(m, t0 + 0.35 * period).y() - f.wrist_rel(m, t0).y(),
            -0.55 * f.skeleton.arm_reach_m());
}

// Each command strokes fast in its direction and returns slower: the hand's peak speed during the
// stroke is higher than during the return.
double peak_speed(const Fixture& f, const GestureMotion& m, double from, double to, int axis) {
  double peak = 0;
  for (double t = from; t + 0.005 <= to; t += 0.005) {
    peak =
        std::max(peak, std::abs(f.wrist_rel(m, t + 0.005)[axis] - f.wrist_rel(m, t)[axis]) / 0.005);
  }
  return peak;
}

TEST(GestureKinematics, CommandsStrokeFastInTheirDirectionAndReturnSlower) {
  struct Case {
    Gesture gesture;
    int axis;
  };
  for (const Case c : {Case{Gesture::kGoUp, 1}, Case{Gesture::kGoDown, 1},
                       Case{Gesture::kMoveRight, 0}, Case{Gesture::kMoveLeft, 0}}) {
    Fixture f;
    const auto m = f.motion(c.gesture);
    const double t0 = m.timing().active_start_s + gesture_period_s(c.gesture);  // a middle cycle
    const double period = gesture_period_s(c.gesture);
    const double stroke = peak_speed(f, m, t0, t0 + 0.35 * period, c.axis);
    const double back = peak_speed(f, m, t0 + 0.35 * period, t0 + period, c.axis);
    EXPECT_GT(stroke, 1.5 * back) << gesture_name(c.gesture);
  }
}

// Seen from far away, the hand's height tells go-up from go-down, and thumbs-up from thumbs-down.
TEST(GestureKinematics, GoUpWorksAboveGoDownAndThumbsUpAboveThumbsDown) {
  Fixture f;
  auto mean_height = [&](Gesture g) {
    const auto m = f.motion(g);
    double sum = 0;
    int n = 0;
    for (double t = m.timing().active_start_s; t <= m.timing().active_end_s; t += 0.02, ++n) {
      sum += f.wrist_rel(m, t).y();
    }
    return sum / n;
  };
  const double L = f.skeleton.arm_reach_m();
  EXPECT_GT(mean_height(Gesture::kGoUp) - mean_height(Gesture::kGoDown), 0.5 * L);
  EXPECT_GT(mean_height(Gesture::kThumbsUp) - mean_height(Gesture::kThumbsDown), 0.5 * L);
}

// The stroke of move-right goes towards the performer's right (-x), of move-left to the left (+x),
// with either arm.
TEST(GestureKinematics, MoveLeftAndMoveRightSweepOppositeWays) {
  for (Side arm : {Side::kLeft, Side::kRight}) {
    Fixture f;
    f.style.arm = arm;
    for (Gesture g : {Gesture::kMoveRight, Gesture::kMoveLeft}) {
      const auto m = f.motion(g);
      const double t0 = m.timing().active_start_s;
      const double period = gesture_period_s(g);
      const double dx = f.wrist_rel(m, t0 + 0.35 * period).x() - f.wrist_rel(m, t0).x();
      // At the end of the stroke the hand is out on the commanded side of the body.
      const double end_x = m.at(t0 + 0.35 * period).body.joints[wrist_joint(arm)].x();
      if (g == Gesture::kMoveRight) {
        EXPECT_LT(dx, -0.25 * f.skeleton.arm_reach_m()) << side_name(arm);
        EXPECT_LT(end_x, -0.15 * f.skeleton.arm_reach_m()) << side_name(arm);
      } else {
        EXPECT_GT(dx, 0.25 * f.skeleton.arm_reach_m()) << side_name(arm);
        EXPECT_GT(end_x, 0.15 * f.skeleton.arm_reach_m()) << side_name(arm);
      }
    }
  }
}

TEST(GestureKinematics, TurnAroundFingertipSweepsAFullCircleEachPeriod) {
  Fixture f;
  const auto m = f.motion(Gesture::kTurnAround);
  const double t0 = m.timing().active_start_s;
  const double period = gesture_period_s(Gesture::kTurnAround);
  const int samples = 64;
  std::vector<Vec3> tips;
  Vec3 centre = Vec3::Zero();
  for (int i = 0; i <= samples; ++i) {
    const BodyPose p = m.at(t0 + period * i / samples).body;
    tips.push_back(index_fingertip(f.skeleton, p, f.style.arm));
    if (i < samples) centre += tips.back() / samples;
  }
  double swept = 0;
  for (int i = 1; i <= samples; ++i) {
    const Vec3 a = tips[i - 1] - centre, b = tips[i] - centre;
    double d = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
    if (d > kPi) d -= 2 * kPi;
    if (d < -kPi) d += 2 * kPi;
    swept += d;
  }
  EXPECT_NEAR(std::abs(swept), 2 * kPi, 0.05);
  EXPECT_EQ(m.at(t0 + 0.1).body.hand(f.style.arm).shape, HandShape::kIndexPointing);
}

TEST(GestureKinematics, StaticGesturesHoldStillAfterReachingThePose) {
  for (Gesture g : {Gesture::kPointing, Gesture::kThumbsUp, Gesture::kThumbsDown, Gesture::kStop}) {
    Fixture f;
    f.style.idle_motion = true;  // the body sways; the arm holds relative to the shoulder
    const auto m = f.motion(g);
    const Vec3 held = f.wrist_rel(m, m.timing().active_start_s);
    for (double t = m.timing().active_start_s; t <= m.timing().active_end_s; t += 0.05) {
      EXPECT_NEAR((f.wrist_rel(m, t) - held).norm(), 0.0, 1e-6) << gesture_name(g) << " t=" << t;
    }
  }
}

TEST(GestureKinematics, GoBackPushesWhereStopHolds) {
  Fixture f;
  auto z_range = [&](Gesture g) {
    const auto m = f.motion(g);
    double lo = 1e9, hi = -1e9;
    for (double t = m.timing().active_start_s; t <= m.timing().active_end_s; t += 0.02) {
      lo = std::min(lo, f.wrist_rel(m, t).z()), hi = std::max(hi, f.wrist_rel(m, t).z());
    }
    return hi - lo;
  };
  EXPECT_GT(z_range(Gesture::kGoBack), 0.2 * f.skeleton.arm_reach_m());
  EXPECT_NEAR(z_range(Gesture::kStop), 0.0, 1e-9);
  // Both show the open palm to the camera.
  const auto stop = f.motion(Gesture::kStop);
  const HandPose hand = stop.at(stop.timing().active_start_s + 0.1).body.hand(f.style.arm);
  EXPECT_EQ(hand.shape, HandShape::kOpen);
  EXPECT_NEAR(hand.palm_normal.z(), 1.0, 1e-9);
}

TEST(GestureKinematics, FollowMeHandMeetsTheHeadOncePerRepetition) {
  Fixture f;
  const auto m = f.motion(Gesture::kFollowMe);
  const double r = f.skeleton.head_radius_m;
  int touches = 0;
  bool touching = false;
  double farthest = 0;
  for (double t = m.timing().active_start_s; t <= m.timing().active_end_s + 1e-9; t += 0.01) {
    const BodyPose p = m.at(t).body;
    const double gap = (palm_centre(f.skeleton, p, f.style.arm) - p.joints[kHead]).norm() - r;
    farthest = std::max(farthest, gap);
    if (gap < 0.02 && !touching) ++touches;
    touching = gap < 0.02;
  }
  EXPECT_EQ(touches, f.style.repetitions + 1);  // at the start of each cycle and at the end
  EXPECT_GT(farthest, 0.08);
}

TEST(GestureKinematics, BeckoningFingersOscillate) {
  Fixture f;
  const auto m = f.motion(Gesture::kBeckoning);
  const double period = gesture_period_s(Gesture::kBeckoning);
  const double t0 = m.timing().active_start_s;
  const HandPose open = m.at(t0 + 0.001).body.hand(f.style.arm);
  const HandPose curled = m.at(t0 + 0.5 * period).body.hand(f.style.arm);
  EXPECT_EQ(curled.shape, HandShape::kFlexing);
  EXPECT_LT(open.flex, 0.01);
  EXPECT_GT(curled.flex, 0.99);
  EXPECT_LT(m.at(t0 + period).body.hand(f.style.arm).flex, 0.01);
}

TEST(GestureKinematics, ArmsRestBeforeAndAfterTheGesture) {
  Fixture f;
  const auto m = f.motion(Gesture::kGoBack);
  const BodyPose rest = rest_pose(f.skeleton);
  const BodyPose before = m.at(0.0).body, after = m.at(m.timing().lower_end_s + 0.01).body;
  EXPECT_NEAR((before.joints[kWristR] - rest.joints[kWristR]).norm(), 0.0, 1e-12);
  EXPECT_NEAR((after.joints[kWristR] - rest.joints[kWristR]).norm(), 0.0, 1e-12);
}

TEST(GestureStyleDraw, EveryDrawnGestureFitsInsideTheClip) {
  Rng rng(5);
  for (int i = 0; i < 400; ++i) {
    const Gesture g = static_cast<Gesture>(i % kGestureCount);
    const GestureStyle s = random_gesture_style(g, performer_traits(i), rng, 4.0);
    const GestureTiming t = gesture_timing(g, s);
    EXPECT_GE(s.speed, 0.7);
    EXPECT_GE(t.raise_start_s, 0.0);
    if (g != Gesture::kNull) {
      EXPECT_LE(t.lower_end_s, 4.0) << gesture_name(g);
    }
  }
}

TEST(Performer, TraitsAreDeterministicAndInRange) {
  for (int id = 0; id < 200; ++id) {
    const PerformerTraits a = performer_traits(id), b = performer_traits(id);
    EXPECT_EQ(a.height_m, b.height_m);
    EXPECT_GE(a.height_m, 1.50);
    EXPECT_LE(a.height_m, 1.95);
    const BodyPose rest = rest_pose(make_skeleton(a));
    const double top = rest.joints[kHead].y() + make_skeleton(a).head_radius_m;
    EXPECT_NEAR(top, a.height_m, 1e-9);
  }
  EXPECT_NE(performer_traits(1).height_m, performer_traits(2).height_m);
}

}  // namespace
}  // namespace digfleet::synth

namespace digfleet::synth {
namespace {

// A clip shorter than a gesture's raise and lower phases still gets a style (no endless search).
TEST(GestureStyle, FitsOrGivesUpOnClipsTooShortForTheGesture) {
  Rng rng(3);
  const PerformerTraits traits = performer_traits(1);
  for (const Gesture g : all_gestures()) {
    const GestureStyle style = random_gesture_style(g, traits, rng, 0.5);
    EXPECT_GE(style.start_s, 0.0) << gesture_name(g);
    EXPECT_GE(style.repetitions, 1) << gesture_name(g);
  }
}

}  // namespace
}  // namespace digfleet::synth
