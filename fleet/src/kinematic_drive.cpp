#include <algorithm>
#include <cmath>

#include "digfleet/fleet/drive.hpp"
#include "digfleet/planner/timing.hpp"

namespace digfleet::fleet {

KinematicDrive::KinematicDrive(const Pose2D& start, KinematicDriveConfig config) : config_(config) {
  state_.pose = start;
}

void KinematicDrive::set_path(const TimedPath& path) {
  path_ = path;
  t_ = 0.0;
  state_.progress = 0.0;
  state_.speed = 0.0;
  state_.turn_rate = 0.0;
  state_.status = path_.empty() ? DriveState::Status::kIdle : DriveState::Status::kMoving;
}

void KinematicDrive::stop() {
  path_ = TimedPath{};
  state_.status = DriveState::Status::kStopped;
  state_.turn_rate = 0.0;
}

void KinematicDrive::set_blocked(bool blocked) {
  blocked_ = blocked;
}

void KinematicDrive::update(double dt_s) {
  if (dt_s <= 0.0) return;
  if (state_.status == DriveState::Status::kStopped) {
    // Brake along the heading.
    const double v = state_.speed;
    const double dv = config_.max_decel * dt_s;
    const double next = std::abs(v) <= dv ? 0.0 : v - std::copysign(dv, v);
    const double mean = 0.5 * (v + next);
    state_.pose.x += mean * dt_s * std::cos(state_.pose.yaw);
    state_.pose.y += mean * dt_s * std::sin(state_.pose.yaw);
    state_.speed = next;
    return;
  }
  if (state_.status != DriveState::Status::kMoving &&
      state_.status != DriveState::Status::kBlocked) {
    return;
  }
  if (blocked_) {
    state_.status = DriveState::Status::kBlocked;
    state_.speed = 0.0;
    state_.turn_rate = 0.0;
    return;
  }
  state_.status = DriveState::Status::kMoving;
  const Pose2D before = state_.pose;
  t_ = std::min(t_ + dt_s, path_.duration_s());
  state_.pose = planner::pose_at(path_, t_);
  const double ds = std::hypot(state_.pose.x - before.x, state_.pose.y - before.y);
  state_.speed = ds / dt_s;
  state_.turn_rate = std::remainder(state_.pose.yaw - before.yaw, 2.0 * M_PI) / dt_s;
  const double duration = path_.duration_s();
  state_.progress = duration > 0.0 ? t_ / duration : 1.0;
  if (t_ >= duration) {
    state_.status = DriveState::Status::kReached;
    state_.speed = 0.0;
    state_.turn_rate = 0.0;
    state_.progress = 1.0;
  }
}

}  // namespace digfleet::fleet
