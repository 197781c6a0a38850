#pragma once
// What the runner needs from the fleet: hand it a command with the user's pose, advance it each
// world step, read the robots back. Two implementations:
//  - make_dds_fleet (the default): digfleet::fleet's InProcessFleet, the coordinator and one
//    robot agent per World robot on one DDS participant, stepped with the world's simulated
//    time; commands go to the coordinator on the command topic, the agents drive the World's
//    robots (turn in place, then sim2d's PathFollower) and report back over DDS;
//  - make_direct_fleet: in-process without DDS, the planner (goal resolution, OMPL paths with
//    the other robots and the users as discs) and sim2d's PathFollower driving the World's robots.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/path.hpp"
#include "digfleet/interpreter/command.hpp"
#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::scenarios {

struct FleetRequest {
  interpreter::Command command;
  std::string user;           // who gave it
  Pose2D user_pose;           // m, m, rad
  double pointing_yaw = 0.0;  // rad, world frame (for pointed targets and go_to)
};

struct FleetLogEvent {
  double time_s = 0.0;
  // command-accepted | command-rejected | assigned | done | failed | stopped (the DDS fleet adds
  // the coordinator's other event kinds: acknowledged, cancelled, robot-joined, ...)
  std::string kind;
  std::string robot;
  std::string message;
};

struct RobotSnapshot {
  std::string name;
  Pose2D pose;
  std::string status = "idle";  // idle | moving | reached | stopped | failed
  std::string action;           // the current or last task's action
  bool has_goal = false;
  Pose2D goal;
  TimedPath path;
};

class FleetDriver {
 public:
  FleetDriver() = default;
  FleetDriver(const FleetDriver&) = delete;
  FleetDriver& operator=(const FleetDriver&) = delete;
  virtual ~FleetDriver() = default;

  // Addresses robots by the command's target and starts their tasks; returns the robots
  // addressed (empty: rejected, with the reason in the events).
  virtual std::vector<std::string> submit(const FleetRequest& request, double now_s) = 0;
  // The users' current poses (follow tasks move with them).
  virtual void update_user(const std::string& user, const Pose2D& pose) = 0;
  // Sets the robots' wheel commands for the next world step of dt (s).
  virtual void update(double now_s, double dt_s) = 0;
  virtual std::vector<RobotSnapshot> robots() const = 0;
  virtual std::vector<FleetLogEvent> take_events() = 0;
  virtual int goals_reached() const = 0;
  virtual bool busy() const = 0;  // some robot is moving
};

struct DirectFleetConfig {
  sim2d::PursuitConfig pursuit;
  double planning_budget_s = 0.5;         // s per path
  double robot_clearance_m = 0.1;         // m added around other robots' discs when planning
  double person_radius_m = 0.45;          // m, disc kept clear around each user when planning
  double follow_replan_distance_m = 0.7;  // m the user moves before a follow goal is re-planned
  double pointing_tolerance_rad = 0.5;    // rad, a pointed robot lies within this of the ray
  unsigned seed = 1;                      // OMPL's
};

// `world` must outlive the driver; robots are the world's robots at creation.
Result<std::unique_ptr<FleetDriver>> make_direct_fleet(sim2d::World& world,
                                                       const DirectFleetConfig& config = {});

struct DdsFleetConfig {
  sim2d::PursuitConfig pursuit;
  double planning_budget_s = 0.5;         // s per path (the coordinator's planner)
  double follow_replan_distance_m = 0.7;  // m the user moves before a follow is sent again
  double pointing_tolerance_rad = 0.5;    // rad, a pointed robot lies within this of the ray
  // DDS domain of the fleet's participant. It is loopback-only with multicast off, no discovery
  // peers and a partition unique to the fleet (InProcessFleet), so parallel runs never meet.
  std::uint32_t domain = 0;
  unsigned seed = 1;  // OMPL's
};

// Coordinator + one agent per robot of `world` (at creation) over DDS in this process; `world`
// must outlive the driver. The robots a command addressed are read from the coordinator's
// events; follow commands are sent again (to the same robot) as the user moves.
Result<std::unique_ptr<FleetDriver>> make_dds_fleet(sim2d::World& world,
                                                    const DdsFleetConfig& config = {});

}  // namespace digfleet::scenarios
