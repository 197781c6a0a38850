#pragma once
// The fleet's value types: what crosses the DDS topics, as plain C++ values (the IDL's C structs
// stay private to the module). Units: metres, radians, seconds.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/command.hpp"

namespace digfleet::fleet {

// Where a robot is with its current task. The numbers travel over DDS: append, never renumber.
enum class TaskState : std::uint8_t {
  kIdle = 0,
  kAcknowledged = 1,  // the agent accepted the assignment
  kWaiting = 2,       // waiting at its start for the traffic schedule
  kExecuting = 3,
  kDone = 4,
  kFailed = 5,
  kBlocked = 6,  // the drive cannot make progress (obstacle); the coordinator replans
  kStopped = 7,  // stop or cancel held the robot
};
std::string_view task_state_name(TaskState state);  // "idle", "acknowledged", ...
bool is_terminal(TaskState state);                  // done, failed, stopped

enum class Health : std::uint8_t { kOk = 0, kDegraded = 1, kFault = 2 };

struct RobotState {
  std::string robot_id;
  std::uint32_t seq = 0;   // per robot, strictly increasing
  double stamp_s = 0.0;    // s, the sender's clock
  Pose2D pose;             // m, m, rad
  double speed = 0.0;      // m/s along the heading
  double turn_rate = 0.0;  // rad/s
  double battery = 1.0;    // 0..1
  std::string task_id;     // "" when idle
  std::uint32_t assignment_seq = 0;
  TaskState task_state = TaskState::kIdle;
  Health health = Health::kOk;
  double footprint_radius = 0.3;  // m
  double max_speed = 1.0;         // m/s
  Pose2D goal;                    // the current task's goal
  std::string action;             // the current task's action
};

// A command from the interpreter, with who gave it and where they stood.
struct FleetCommand {
  interpreter::Command command;
  std::string source_user = "user";
  std::uint32_t seq = 0;      // per user, strictly increasing (0: the coordinator numbers it)
  Pose2D user;                // m, m, rad: the user's pose
  double pointing_yaw = 0.0;  // rad, world frame, for pointing commands
};

struct Assignment {
  std::string robot_id;
  std::uint32_t seq = 0;  // per robot, strictly increasing
  std::string task_id;
  std::string action;  // planner action name; "stop" and "cancel" hold the robot
  Pose2D goal;
  TimedPath path;
  double start_delay_s = 0.0;  // s to wait before starting (traffic schedule)
};

struct StopOrder {
  std::string robot_id;  // "*" addresses every robot
  std::uint32_t seq = 0;
  std::string reason;
};

struct TaskStatus {
  std::string robot_id;
  std::uint32_t seq = 0;
  std::string task_id;
  std::uint32_t assignment_seq = 0;
  TaskState state = TaskState::kIdle;
  double progress = 0.0;  // 0..1
  std::string message;
  double stamp_s = 0.0;
};

struct Heartbeat {
  std::string robot_id;
  std::uint32_t seq = 0;
  double stamp_s = 0.0;
};

// What the coordinator did and saw, in order: for tests, logs and the user's feedback topic.
struct FleetEvent {
  enum class Kind : std::uint8_t {
    kCommandAccepted = 0,
    kCommandRejected = 1,  // unknown action or robot, nothing addressed, no free robot
    kAssigned = 2,
    kAcknowledged = 3,
    kDone = 4,
    kFailed = 5,
    kBlocked = 6,
    kStopped = 7,
    kCancelled = 8,
    kRobotJoined = 9,
    kRobotLost = 10,
    kReassigned = 11,
    kMessageRejected = 12,  // malformed, out of range or stale input
  } kind = Kind::kCommandAccepted;
  double time_s = 0.0;  // s, the coordinator's clock
  std::string robot_id;
  std::string task_id;
  std::string message;
};
std::string_view event_kind_name(FleetEvent::Kind kind);  // "command-accepted", ...

// Input checks, pure: finite numbers, ranges, non-empty ids. The error names the field.
Status validate(const RobotState& state);
Status validate(const FleetCommand& command);
Status validate(const Assignment& assignment);
Status validate(const TaskStatus& status);

}  // namespace digfleet::fleet
