#include "digfleet/synth/gesture.hpp"

namespace digfleet::synth {
namespace {
constexpr std::array<std::string_view, kGestureCount> kNames = {
    "go-back",   "go-up",    "go-down",   "move-right",  "move-left", "turn-around", "beckoning",
    "follow-me", "pointing", "thumbs-up", "thumbs-down", "stop",      "null"};
}  // namespace

std::array<Gesture, kGestureCount> all_gestures() {
  std::array<Gesture, kGestureCount> gestures{};
  for (int id = 0; id < kGestureCount; ++id) gestures[id] = static_cast<Gesture>(id);
  return gestures;
}

std::string_view gesture_name(Gesture gesture) {
  return kNames.at(static_cast<int>(gesture));
}

std::optional<Gesture> parse_gesture(std::string_view name) {
  for (int id = 0; id < kGestureCount; ++id) {
    if (kNames[id] == name) return static_cast<Gesture>(id);
  }
  return std::nullopt;
}

std::optional<Gesture> gesture_from_id(int id) {
  if (id < 0 || id >= kGestureCount) return std::nullopt;
  return static_cast<Gesture>(id);
}

bool is_static_gesture(Gesture gesture) {
  return gesture == Gesture::kPointing || gesture == Gesture::kThumbsUp ||
         gesture == Gesture::kThumbsDown || gesture == Gesture::kStop;
}

Gesture mirrored(Gesture gesture) {
  if (gesture == Gesture::kMoveLeft) return Gesture::kMoveRight;
  if (gesture == Gesture::kMoveRight) return Gesture::kMoveLeft;
  return gesture;
}

}  // namespace digfleet::synth
