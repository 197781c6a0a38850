#pragma once
// The fleet's topics: names (ROS 2 style "rt/" prefix) and the QoS each is written and read
// with. fleet/README.md has the same table with the reasons.

#include <string_view>

#include "digfleet/fleet/dds.hpp"

namespace digfleet::fleet::topics {

inline constexpr std::string_view kCommand = "rt/digfleet/command";
inline constexpr std::string_view kStop = "rt/digfleet/stop";
inline constexpr std::string_view kAssignment = "rt/digfleet/assignment";
inline constexpr std::string_view kRobotState = "rt/digfleet/robot_state";
inline constexpr std::string_view kTaskStatus = "rt/digfleet/task_status";
inline constexpr std::string_view kHeartbeat = "rt/digfleet/heartbeat";
inline constexpr std::string_view kFeedback = "rt/digfleet/feedback";

// Reliable, keep-last 64, volatile: every command counts, a late coordinator must not act on
// old ones.
inline QosSpec command_qos() {
  return {true, false, 64, 0.0, 0.0};
}
// Reliable, keep-last 16, volatile: a stop is for now, not for a robot that joins later.
inline QosSpec stop_qos() {
  return {true, false, 16, 0.0, 0.0};
}
// Reliable, transient-local, keep-last 1 per robot: a restarted agent gets its current order.
inline QosSpec assignment_qos() {
  return {true, true, 1, 0.0, 0.0};
}
// Best effort, keep-last 1, deadline 0.5 s: high rate, only the newest matters.
inline QosSpec robot_state_qos() {
  return {false, false, 1, 0.5, 0.0};
}
// Reliable, transient-local, keep-last 8 per robot: a restarted coordinator sees the latest.
inline QosSpec task_status_qos() {
  return {true, true, 8, 0.0, 0.0};
}
// Reliable, keep-last 1, automatic liveliness with a 1 s lease: a lost robot is noticed.
inline QosSpec heartbeat_qos(double lease_s = 1.0) {
  return {true, false, 1, 0.0, lease_s};
}
// Reliable, keep-last 32, volatile.
inline QosSpec feedback_qos() {
  return {true, false, 32, 0.0, 0.0};
}

}  // namespace digfleet::fleet::topics
