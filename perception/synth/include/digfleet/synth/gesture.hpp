#pragma once
// The 13 gesture classes of the DiG-Net paper (section 3.1). Class ids are fixed: the order is
// the paper's and DESIGN.md's table.

#include <array>
#include <optional>
#include <string_view>

namespace digfleet::synth {

enum class Gesture : int {
  kGoBack = 0,
  kGoUp = 1,
  kGoDown = 2,
  kMoveRight = 3,
  kMoveLeft = 4,
  kTurnAround = 5,
  kBeckoning = 6,
  kFollowMe = 7,
  kPointing = 8,
  kThumbsUp = 9,
  kThumbsDown = 10,
  kStop = 11,
  kNull = 12,
};

inline constexpr int kGestureCount = 13;

// Every gesture in class-id order.
std::array<Gesture, kGestureCount> all_gestures();

// Canonical names ("go-back", ..., "null").
std::string_view gesture_name(Gesture gesture);
std::optional<Gesture> parse_gesture(std::string_view name);
std::optional<Gesture> gesture_from_id(int id);

// The paper's four static gestures: pointing, thumbs-up, thumbs-down, stop.
bool is_static_gesture(Gesture gesture);

// The label after a horizontal flip of the image: move-left and move-right swap; all others
// keep their label (the performing arm swaps too, which the label does not encode).
Gesture mirrored(Gesture gesture);

}  // namespace digfleet::synth
