#pragma once
// Generic access to the fleet's topics for tools, operators and tests: FleetWriter writes any
// fleet value on its topic (creating the writer on first use, so a participant whose permissions
// forbid a topic fails exactly there), FleetMonitor takes what arrived on the topics it reads.

#include <memory>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/fleet/dds.hpp"
#include "digfleet/fleet/types.hpp"

namespace digfleet::fleet {

class FleetWriter {
 public:
  explicit FleetWriter(Participant& participant);
  ~FleetWriter();
  FleetWriter(const FleetWriter&) = delete;
  FleetWriter& operator=(const FleetWriter&) = delete;
  // Errors: the writer cannot be created (e.g. "not allowed by security") or the write failed.
  Status write(const FleetCommand& value);
  Status write(const RobotState& value);
  Status write(const Assignment& value);
  Status write(const TaskStatus& value);
  Status write(const StopOrder& value);
  // Readers matched by the command writer (0 before it exists).
  int command_readers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class FleetMonitor {
 public:
  static Result<std::unique_ptr<FleetMonitor>> create(Participant& participant);
  ~FleetMonitor();
  FleetMonitor(const FleetMonitor&) = delete;
  FleetMonitor& operator=(const FleetMonitor&) = delete;
  std::vector<RobotState> take_states();
  std::vector<TaskStatus> take_statuses();
  std::vector<Assignment> take_assignments();
  std::vector<FleetEvent> take_feedback();
  // Blocks until one of the monitored topics has data, at most `timeout_s`.
  void wait(double timeout_s);

 private:
  struct Impl;
  explicit FleetMonitor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::fleet
