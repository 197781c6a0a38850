#pragma once
// A robot agent: takes its stop orders (first) and assignments from the coordinator, drives the
// path through a Drive, acknowledges each assignment and reports waiting, executing, done,
// failed and blocked on the task-status topic, publishes its state at state_period_s and keeps
// its liveliness (heartbeat). Stale (older sequence number) and malformed assignments are
// rejected and counted. No thread: step(now) does the work.

#include <cstdint>
#include <memory>
#include <string>

#include "digfleet/core/result.hpp"
#include "digfleet/fleet/dds.hpp"
#include "digfleet/fleet/drive.hpp"
#include "digfleet/fleet/types.hpp"

namespace digfleet::fleet {

struct AgentConfig {
  std::string robot_id;                // required, unique in the fleet
  double state_period_s = 0.05;        // s, 20 Hz state
  double heartbeat_period_s = 0.25;    // s
  double liveliness_lease_s = 1.0;     // s, the heartbeat writer's automatic liveliness lease
  double blocked_after_s = 2.0;        // s without progress while moving: report blocked
  double battery_drain_per_m = 0.001;  // battery fraction per metre driven
  // Sequence numbers start above this: a restarted process passes a clock-based value so its
  // messages are not taken for stale ones of its predecessor.
  std::uint32_t initial_seq = 0;
};

struct AgentStats {
  std::uint64_t assignments = 0;        // accepted
  std::uint64_t stops = 0;              // stop orders obeyed
  std::uint64_t states = 0;             // published
  std::uint64_t rejected_messages = 0;  // stale or malformed assignments
};

class RobotAgent {
 public:
  static Result<std::unique_ptr<RobotAgent>> create(Participant& participant,
                                                    std::unique_ptr<Drive> drive,
                                                    const AgentConfig& config);
  ~RobotAgent();
  RobotAgent(const RobotAgent&) = delete;
  RobotAgent& operator=(const RobotAgent&) = delete;

  // Reads stops, then assignments; advances the drive by the time since the last step;
  // publishes status changes, the state (at its period) and the heartbeat. now_s: own clock.
  void step(double now_s);

  RobotState state() const;
  const std::string& id() const;
  Drive& drive();
  AgentStats stats() const;

 private:
  struct Impl;
  explicit RobotAgent(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::fleet
