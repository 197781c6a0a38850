#include "digfleet/synth/camera.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace digfleet::synth {

double CameraIntrinsics::focal_px() const {
  return 0.5 * width_px / std::tan(0.5 * horizontal_fov_deg * std::numbers::pi / 180.0);
}

Camera::Camera(const CameraIntrinsics& intrinsics, const CameraPose& pose)
    : intrinsics_(intrinsics), pose_(pose), focal_px_(intrinsics.focal_px()) {
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double cp = std::cos(pose.pitch_rad), sp = std::sin(pose.pitch_rad);
  const Vec3 forward{sy * cp, -sp, cy * cp};
  Vec3 right = forward.cross(Vec3::UnitY()).normalized();
  Vec3 down = forward.cross(right).normalized();
  if (pose.roll_rad != 0.0) {
    const Eigen::AngleAxisd roll(pose.roll_rad, forward);
    right = roll * right;
    down = roll * down;
  }
  rotation_.row(0) = right.transpose();
  rotation_.row(1) = down.transpose();
  rotation_.row(2) = forward.transpose();
}

Vec3 Camera::ray_direction(double u, double v) const {
  const Vec3 camera_ray{(u - intrinsics_.cx()) / focal_px_, (v - intrinsics_.cy()) / focal_px_,
                        1.0};
  return (rotation_.transpose() * camera_ray).normalized();
}

}  // namespace digfleet::synth
