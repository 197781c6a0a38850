#pragma once
// The fleet's Drive on sim2d: a robot of a sim2d::World steered by sim2d's PathFollower
// (regulated pure pursuit). update(dt) reads the robot's state from the world and sets its
// velocity command; whoever owns the world steps it (World::step_for(dt)) after the update.
// A separate library (digfleet_fleet_sim) so that digfleet_fleet does not depend on sim2d.

#include <memory>

#include "digfleet/core/result.hpp"
#include "digfleet/fleet/drive.hpp"
#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::fleet {

class SimDrive final : public Drive {
 public:
  // `world` must outlive the drive. Error: the robot is not in the world.
  static Result<std::unique_ptr<SimDrive>> create(sim2d::World& world, sim2d::RobotId robot,
                                                  const sim2d::PursuitConfig& pursuit = {});
  void set_path(const TimedPath& path) override;
  void stop() override;
  void update(double dt_s) override;
  DriveState state() const override;
  double footprint_radius() const override { return radius_; }
  double max_speed() const override { return max_speed_; }

 private:
  SimDrive(sim2d::World& world, sim2d::RobotId robot, const sim2d::PursuitConfig& pursuit,
           double radius, double max_speed);
  sim2d::World* world_;  // not owned
  sim2d::RobotId robot_;
  sim2d::PathFollower follower_;
  double radius_;
  double max_speed_;
  double path_length_ = 0.0;  // m
  bool has_path_ = false;
};

}  // namespace digfleet::fleet
