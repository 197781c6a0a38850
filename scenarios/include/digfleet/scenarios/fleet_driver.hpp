#pragma once
// What the runner needs from the fleet: hand it a command with the user's pose, advance it each
// world step, read the robots back. DirectFleet implements it in-process with the planner (goal
// resolution, OMPL paths with the other robots as discs) and sim2d's PathFollower driving the
// World's robots. The values mirror digfleet::fleet's FleetCommand and events so that the fleet
// module's in-process coordinator can stand behind the same interface.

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
  std::string kind;  // command-accepted | command-rejected | assigned | done | failed | stopped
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

}  // namespace digfleet::scenarios
