#pragma once
// The gesture vocabulary as the interpreter sees it: 13 class ids with the paper's names. The
// interpreter depends on no other module, so it keeps its own copy of the table in DESIGN.md;
// a test checks it against the generator's.

#include <array>
#include <optional>
#include <string_view>

namespace digfleet::interpreter {

inline constexpr int kGestureCount = 13;
inline constexpr int kNullGesture = 12;
inline constexpr int kStopGesture = 11;

inline constexpr std::array<std::string_view, kGestureCount> kGestureNames = {
    "go-back",   "go-up",    "go-down",   "move-right",  "move-left", "turn-around", "beckoning",
    "follow-me", "pointing", "thumbs-up", "thumbs-down", "stop",      "null"};

constexpr std::string_view gesture_name(int id) {
  return id >= 0 && id < kGestureCount ? kGestureNames[static_cast<std::size_t>(id)] : "?";
}

constexpr std::optional<int> gesture_id(std::string_view name) {
  for (int id = 0; id < kGestureCount; ++id) {
    if (kGestureNames[static_cast<std::size_t>(id)] == name) return id;
  }
  return std::nullopt;
}

}  // namespace digfleet::interpreter
