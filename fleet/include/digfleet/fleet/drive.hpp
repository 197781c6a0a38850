#pragma once
// What a robot agent drives: set a path, stop, advance, read back. sim2d's PathFollower + World
// implement it in digfleet_fleet_sim (fleet/sim/); KinematicDrive here is an exact unicycle
// that follows the path's poses in time, for unit tests and headless fleets. Every
// implementation passes the same contract test (tests/fleet/drive_contract_test.cpp).

#include <memory>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"

namespace digfleet::fleet {

struct DriveState {
  enum class Status { kIdle, kMoving, kReached, kStopped, kBlocked, kFailed };
  Status status = Status::kIdle;
  Pose2D pose;             // m, m, rad
  double speed = 0.0;      // m/s along the heading
  double turn_rate = 0.0;  // rad/s
  double progress = 0.0;   // 0..1 along the current path
};

class Drive {
 public:
  virtual ~Drive() = default;
  Drive() = default;
  Drive(const Drive&) = delete;
  Drive& operator=(const Drive&) = delete;

  // Starts the path (world frame, times from now); an empty path holds the robot (kIdle).
  virtual void set_path(const TimedPath& path) = 0;
  // Brakes to a halt; then kStopped.
  virtual void stop() = 0;
  // Advances the controller by dt (s). A drive backed by a simulator only sets the command; the
  // simulator's owner steps the physics.
  virtual void update(double dt_s) = 0;
  virtual DriveState state() const = 0;
  // m, the robot's disc footprint and its top speed (m/s): the agent reports them for bids.
  virtual double footprint_radius() const = 0;
  virtual double max_speed() const = 0;
};

struct KinematicDriveConfig {
  double footprint_radius = 0.3;  // m
  double max_speed = 1.0;         // m/s (reported; the path's timing sets the motion)
  double max_decel = 1.0;         // m/s^2, braking on stop()
  double goal_tolerance = 0.02;   // m
};

// Follows the path's poses exactly in time (planner::pose_at semantics, linear between points).
// stop() brakes along the heading at max_decel. blocked(true) freezes it (reports kBlocked),
// for tests of the blocked path.
class KinematicDrive final : public Drive {
 public:
  explicit KinematicDrive(const Pose2D& start, KinematicDriveConfig config = {});
  void set_path(const TimedPath& path) override;
  void stop() override;
  void update(double dt_s) override;
  DriveState state() const override { return state_; }
  double footprint_radius() const override { return config_.footprint_radius; }
  double max_speed() const override { return config_.max_speed; }
  void set_blocked(bool blocked);

 private:
  KinematicDriveConfig config_;
  TimedPath path_;
  double t_ = 0.0;  // s along path_
  bool blocked_ = false;
  DriveState state_;
};

}  // namespace digfleet::fleet
