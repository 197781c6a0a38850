#include "digfleet/interpreter/vocabulary.hpp"

#include <gtest/gtest.h>

#include "digfleet/synth/gesture.hpp"

namespace digfleet::interpreter {
namespace {

// The interpreter keeps its own copy of DESIGN.md's gesture table; it must match the generator's.
TEST(Vocabulary, MatchesTheGeneratorsGestureTable) {
  ASSERT_EQ(kGestureCount, synth::kGestureCount);
  for (int id = 0; id < kGestureCount; ++id) {
    EXPECT_EQ(gesture_name(id), synth::gesture_name(static_cast<synth::Gesture>(id)));
    EXPECT_EQ(gesture_id(gesture_name(id)), id);
  }
  EXPECT_EQ(kStopGesture, static_cast<int>(synth::Gesture::kStop));
  EXPECT_EQ(kNullGesture, static_cast<int>(synth::Gesture::kNull));
  EXPECT_FALSE(gesture_id("wave").has_value());
}

}  // namespace
}  // namespace digfleet::interpreter
