#include "digfleet/synth/gesture.hpp"

#include <gtest/gtest.h>

namespace digfleet::synth {
namespace {

TEST(Gesture, ClassIdsFollowThePapersOrder) {
  EXPECT_EQ(static_cast<int>(Gesture::kGoBack), 0);
  EXPECT_EQ(static_cast<int>(Gesture::kTurnAround), 5);
  EXPECT_EQ(static_cast<int>(Gesture::kStop), 11);
  EXPECT_EQ(static_cast<int>(Gesture::kNull), 12);
  EXPECT_EQ(gesture_name(Gesture::kFollowMe), "follow-me");
}

TEST(Gesture, NamesRoundTripForEveryClass) {
  for (Gesture g : all_gestures()) {
    EXPECT_EQ(parse_gesture(gesture_name(g)), g);
    EXPECT_EQ(gesture_from_id(static_cast<int>(g)), g);
  }
  EXPECT_FALSE(parse_gesture("wave").has_value());
  EXPECT_FALSE(gesture_from_id(13).has_value());
  EXPECT_FALSE(gesture_from_id(-1).has_value());
}

TEST(Gesture, ExactlyFourStaticGestures) {
  int count = 0;
  for (Gesture g : all_gestures()) count += is_static_gesture(g) ? 1 : 0;
  EXPECT_EQ(count, 4);
  EXPECT_TRUE(is_static_gesture(Gesture::kStop));
  EXPECT_FALSE(is_static_gesture(Gesture::kGoBack));
}

TEST(Gesture, HorizontalFlipSwapsOnlyMoveLeftAndMoveRight) {
  EXPECT_EQ(mirrored(Gesture::kMoveLeft), Gesture::kMoveRight);
  EXPECT_EQ(mirrored(Gesture::kMoveRight), Gesture::kMoveLeft);
  for (Gesture g : all_gestures()) {
    if (g != Gesture::kMoveLeft && g != Gesture::kMoveRight) {
      EXPECT_EQ(mirrored(g), g);
    }
  }
}

}  // namespace
}  // namespace digfleet::synth
