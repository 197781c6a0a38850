#pragma once
// The whole fleet in one process: a coordinator and N robot agents on one DDS participant,
// stepped with simulated time. The same objects as in the multi-process fleet exchange the same
// messages over the same topics (Cyclone delivers to local readers synchronously inside write),
// so a step is deterministic given the drives. The participant's partition is unique per fleet
// and it has no discovery peers, so fleets in other tests or processes are never seen.
//
// Typical use (scenarios):
//   auto fleet = InProcessFleet::create(map).value();
//   fleet->add_robot("r1", std::make_unique<MyDrive>(...));
//   fleet->submit(command);
//   for (...) { fleet->step(dt); world.step(); }   // drives read the world
//   fleet->robot_state("r1")->pose; fleet->events();

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/fleet/agent.hpp"
#include "digfleet/fleet/coordinator.hpp"
#include "digfleet/fleet/drive.hpp"
#include "digfleet/fleet/types.hpp"

namespace digfleet::fleet {

struct InProcessFleetConfig {
  DdsConfig dds;  // partition and peers are overridden (unique, none)
  CoordinatorConfig coordinator;
  AgentConfig agent;  // defaults for every robot; robot_id is set by add_robot
  planner::GeometryConfig geometry;
};

class InProcessFleet {
 public:
  static Result<std::unique_ptr<InProcessFleet>> create(const MapDescription& map,
                                                        const InProcessFleetConfig& config = {});
  ~InProcessFleet();
  InProcessFleet(const InProcessFleet&) = delete;
  InProcessFleet& operator=(const InProcessFleet&) = delete;

  // Adds a robot agent driving `drive`. Error: duplicate or empty id.
  Status add_robot(const std::string& robot_id, std::unique_ptr<Drive> drive);
  // Adds a robot with a KinematicDrive at `start`.
  Status add_robot(const std::string& robot_id, const Pose2D& start);
  // Destroys the agent (its writers go away: the coordinator sees the robot lost at once).
  Status remove_robot(const std::string& robot_id);

  // Writes the command on the command topic; the coordinator handles it in the next step.
  Status submit(const FleetCommand& command);
  // Advances simulated time by dt (s): every agent steps (driving its drive by dt), then the
  // coordinator.
  void step(double dt_s);
  // Steps until every task is done, failed or stopped, or `timeout_s` of simulated time passed.
  // Returns whether the fleet became idle.
  bool run_until_idle(double timeout_s, double dt_s = 0.05);

  double time_s() const;
  std::vector<std::string> robot_ids() const;
  std::optional<RobotState> robot_state(const std::string& robot_id) const;  // from the agent
  std::vector<RobotState> robot_states() const;
  const std::vector<FleetEvent>& events() const;  // the coordinator's
  std::vector<TaskView> tasks() const;
  Coordinator& coordinator();
  RobotAgent* agent(const std::string& robot_id);  // nullptr when unknown
  Participant& participant();

 private:
  struct Impl;
  explicit InProcessFleet(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::fleet
