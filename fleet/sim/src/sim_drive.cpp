#include "digfleet/fleet_sim/sim_drive.hpp"

#include <algorithm>
#include <cmath>

namespace digfleet::fleet {

Result<std::unique_ptr<SimDrive>> SimDrive::create(sim2d::World& world, sim2d::RobotId robot,
                                                   const sim2d::PursuitConfig& pursuit) {
  Result<sim2d::RobotConfig> config = world.robot_config(robot);
  if (!config) return config.error();
  return std::unique_ptr<SimDrive>(
      new SimDrive(world, robot, pursuit, config.value().radius, config.value().max_speed));
}

SimDrive::SimDrive(sim2d::World& world, sim2d::RobotId robot, const sim2d::PursuitConfig& pursuit,
                   double radius, double max_speed)
    : world_(&world), robot_(robot), follower_(pursuit), radius_(radius), max_speed_(max_speed) {}

void SimDrive::set_path(const TimedPath& path) {
  follower_.set_path(path);
  has_path_ = !path.empty();
  path_length_ = 0.0;
  for (size_t i = 1; i < path.points.size(); ++i) {
    path_length_ += std::hypot(path.points[i].pose.x - path.points[i - 1].pose.x,
                               path.points[i].pose.y - path.points[i - 1].pose.y);
  }
}

void SimDrive::stop() {
  follower_.stop();
}

void SimDrive::update(double dt_s) {
  Result<sim2d::RobotState> s = world_->robot(robot_);
  if (!s || dt_s <= 0.0) return;
  const sim2d::RobotState& st = s.value();
  const double clearance = world_->obstacle_distance({st.pose.x, st.pose.y}, 2.0) - radius_;
  const sim2d::VelocityCommand cmd = follower_.update(st.pose, st.speed, dt_s, clearance);
  (void)world_->set_velocity(robot_, cmd.speed, cmd.turn_rate);
}

DriveState SimDrive::state() const {
  DriveState d;
  if (Result<sim2d::RobotState> s = world_->robot(robot_)) {
    d.pose = s.value().pose;
    d.speed = s.value().speed;
    d.turn_rate = s.value().turn_rate;
  }
  using F = sim2d::PathFollower::Status;
  switch (follower_.status()) {
    case F::kIdle:
      d.status = DriveState::Status::kIdle;
      break;
    case F::kTracking:
      d.status = DriveState::Status::kMoving;
      break;
    case F::kStopping:
    case F::kStopped:
      d.status = DriveState::Status::kStopped;
      break;
    case F::kReached:
      d.status = DriveState::Status::kReached;
      break;
  }
  if (follower_.status() == F::kReached) {
    d.progress = 1.0;
  } else if (has_path_ && path_length_ > 0.0) {
    d.progress = std::clamp(1.0 - follower_.remaining() / path_length_, 0.0, 1.0);
  }
  return d;
}

}  // namespace digfleet::fleet
