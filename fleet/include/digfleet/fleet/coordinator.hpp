#pragma once
// The coordinator: reads commands, resolves the robots they address (named, pointed at,
// nearest free by bids, all), resolves each goal (planner::resolve_goal), plans with the other
// robots as obstacles, negotiates the path into the traffic schedule, publishes assignments;
// watches states, task statuses and liveliness; replans a blocked robot; reassigns the task of
// a lost robot (liveliness lost or silent for robot_timeout_s) to another. Stop commands are
// handled, and the stop orders written, before anything else read in the same step.
//
// It keeps no thread: step(now) does the work, so the same object runs in a process loop
// (wall clock) or in an InProcessFleet (simulated clock).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/fleet/allocation.hpp"
#include "digfleet/fleet/dds.hpp"
#include "digfleet/fleet/types.hpp"
#include "digfleet/planner/geometry.hpp"
#include "digfleet/planner/goals.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/planner/traffic.hpp"

namespace digfleet::fleet {

struct CoordinatorConfig {
  planner::PlannerConfig planner;  // footprint_radius is the default for unknown robots
  planner::ScheduleConfig schedule;
  planner::GoalConfig goals;
  AllocationConfig allocation;
  double robot_timeout_s = 1.5;   // s without a state or heartbeat (own clock): lost
  int max_replans = 3;            // a blocked robot is replanned this often, then failed
  double min_confidence = 0.0;    // commands below this confidence are rejected
  std::string task_prefix = "t";  // task ids are PREFIX1, PREFIX2, ...: make it unique per run
};

// A task: one command's work for one robot.
struct TaskView {
  std::string task_id;
  std::string robot_id;  // current assignee ("" when waiting for a robot)
  std::string action;
  Pose2D goal;
  TaskState state = TaskState::kIdle;
  int reassignments = 0;
  int replans = 0;
};

struct RobotView {
  RobotState state;  // the last accepted state
  bool alive = false;
  double last_heard_s = 0.0;  // coordinator clock
};

struct CoordinatorStats {
  std::uint64_t commands = 0;           // accepted
  std::uint64_t assignments = 0;        // written
  std::uint64_t states = 0;             // accepted
  std::uint64_t rejected_messages = 0;  // malformed, out of range, stale or from unknown robots
};

class Coordinator {
 public:
  static Result<std::unique_ptr<Coordinator>> create(
      Participant& participant, std::shared_ptr<const planner::MapGeometry> map,
      const CoordinatorConfig& config = {});
  ~Coordinator();
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  // Handles a command now, as if it came on the command topic.
  void submit(const FleetCommand& command, double now_s);
  // One round: stops first, then liveliness, task statuses, states, commands; replans and
  // reassigns; publishes. now_s: the coordinator's clock (s), non-decreasing.
  void step(double now_s);

  std::vector<RobotView> robots() const;
  std::optional<RobotView> robot(const std::string& robot_id) const;
  std::vector<TaskView> tasks() const;
  const std::vector<FleetEvent>& events() const;
  CoordinatorStats stats() const;

 private:
  struct Impl;
  explicit Coordinator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::fleet
