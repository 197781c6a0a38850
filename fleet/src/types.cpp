#include "digfleet/fleet/types.hpp"

#include <cmath>

namespace digfleet::fleet {
namespace {

bool finite(const Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

}  // namespace

std::string_view task_state_name(TaskState state) {
  switch (state) {
    case TaskState::kIdle:
      return "idle";
    case TaskState::kAcknowledged:
      return "acknowledged";
    case TaskState::kWaiting:
      return "waiting";
    case TaskState::kExecuting:
      return "executing";
    case TaskState::kDone:
      return "done";
    case TaskState::kFailed:
      return "failed";
    case TaskState::kBlocked:
      return "blocked";
    case TaskState::kStopped:
      return "stopped";
  }
  return "unknown";
}

bool is_terminal(TaskState state) {
  return state == TaskState::kDone || state == TaskState::kFailed || state == TaskState::kStopped;
}

std::string_view event_kind_name(FleetEvent::Kind kind) {
  using K = FleetEvent::Kind;
  switch (kind) {
    case K::kCommandAccepted:
      return "command-accepted";
    case K::kCommandRejected:
      return "command-rejected";
    case K::kAssigned:
      return "assigned";
    case K::kAcknowledged:
      return "acknowledged";
    case K::kDone:
      return "done";
    case K::kFailed:
      return "failed";
    case K::kBlocked:
      return "blocked";
    case K::kStopped:
      return "stopped";
    case K::kCancelled:
      return "cancelled";
    case K::kRobotJoined:
      return "robot-joined";
    case K::kRobotLost:
      return "robot-lost";
    case K::kReassigned:
      return "reassigned";
    case K::kMessageRejected:
      return "message-rejected";
  }
  return "unknown";
}

Status validate(const RobotState& s) {
  const std::string who = "robot state '" + s.robot_id + "': ";
  if (s.robot_id.empty()) return Error{"robot state: robot_id is empty"};
  if (!finite(s.pose)) return Error{who + "pose is not finite"};
  if (!finite(s.goal)) return Error{who + "goal is not finite"};
  if (!std::isfinite(s.speed) || !std::isfinite(s.turn_rate))
    return Error{who + "velocity is not finite"};
  if (!(s.battery >= 0.0 && s.battery <= 1.0)) return Error{who + "battery outside [0, 1]"};
  if (!(s.footprint_radius > 0.0 && s.footprint_radius < 10.0)) {
    return Error{who + "footprint_radius outside (0, 10) m"};
  }
  if (!(s.max_speed > 0.0 && s.max_speed < 20.0))
    return Error{who + "max_speed outside (0, 20) m/s"};
  if (static_cast<int>(s.task_state) > static_cast<int>(TaskState::kStopped)) {
    return Error{who + "task_state out of range"};
  }
  return Status::success();
}

Status validate(const FleetCommand& c) {
  const std::string who = "command from '" + c.source_user + "': ";
  if (c.command.action.empty()) return Error{who + "action is empty"};
  if (!finite(c.user) || !std::isfinite(c.pointing_yaw))
    return Error{who + "user pose is not finite"};
  if (!(c.command.confidence >= 0.0 && c.command.confidence <= 1.0)) {
    return Error{who + "confidence outside [0, 1]"};
  }
  if (!(c.command.scale > 0.0) || !std::isfinite(c.command.scale))
    return Error{who + "scale must be positive"};
  if (static_cast<int>(c.command.target.kind) > static_cast<int>(interpreter::TargetKind::kNamed)) {
    return Error{who + "target kind out of range"};
  }
  for (const interpreter::Parameter& p : c.command.parameters) {
    if (p.value.is_number && !std::isfinite(p.value.number)) {
      return Error{who + "parameter '" + p.name + "' is not finite"};
    }
  }
  return Status::success();
}

Status validate(const Assignment& a) {
  const std::string who = "assignment for '" + a.robot_id + "': ";
  if (a.robot_id.empty()) return Error{"assignment: robot_id is empty"};
  if (!finite(a.goal)) return Error{who + "goal is not finite"};
  if (!(a.start_delay_s >= 0.0) || !std::isfinite(a.start_delay_s)) {
    return Error{who + "start_delay_s must be >= 0"};
  }
  double last_t = 0.0;
  for (const PathPoint& p : a.path.points) {
    if (!finite(p.pose) || !std::isfinite(p.time_s) || !std::isfinite(p.speed)) {
      return Error{who + "path point is not finite"};
    }
    if (p.time_s < last_t) return Error{who + "path times decrease"};
    last_t = p.time_s;
  }
  return Status::success();
}

Status validate(const TaskStatus& s) {
  if (s.robot_id.empty()) return Error{"task status: robot_id is empty"};
  if (static_cast<int>(s.state) > static_cast<int>(TaskState::kStopped)) {
    return Error{"task status from '" + s.robot_id + "': state out of range"};
  }
  if (!std::isfinite(s.progress))
    return Error{"task status from '" + s.robot_id + "': progress is not finite"};
  return Status::success();
}

}  // namespace digfleet::fleet
