#pragma once
// Pinhole camera. World frame: +y up, the floor is y = 0. Camera frame (OpenCV): +x right,
// +y down, +z along the optical axis. Angles in radians, lengths in metres, image in pixels.

#include <Eigen/Core>

#include "digfleet/synth/performer.hpp"

namespace digfleet::synth {

struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double horizontal_fov_deg = 60.0;

  // Focal length in pixels: f = (W / 2) / tan(hfov / 2); 554.3 px for 640 px and 60 degrees.
  double focal_px() const;
  double cx() const { return 0.5 * width_px; }
  double cy() const { return 0.5 * height_px; }
};

struct CameraPose {
  Vec3 position{0, 1.0, 0};  // world (metres); height above the floor is position.y()
  double yaw_rad = 0.0;      // heading of the optical axis about +y; 0 looks along world +z
  double pitch_rad = 0.0;    // positive tilts the camera down
  double roll_rad = 0.0;     // about the optical axis
};

class Camera {
 public:
  Camera() : Camera(CameraIntrinsics{}, CameraPose{}) {}
  Camera(const CameraIntrinsics& intrinsics, const CameraPose& pose);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const CameraPose& pose() const { return pose_; }
  double focal_px() const { return focal_px_; }

  Vec3 to_camera(const Vec3& world) const { return rotation_ * (world - pose_.position); }
  Vec3 direction_to_camera(const Vec3& world_direction) const {
    return rotation_ * world_direction;
  }
  // Pixel of a camera-frame point (z > 0).
  Eigen::Vector2d project(const Vec3& camera_point) const {
    return {intrinsics_.cx() + focal_px_ * camera_point.x() / camera_point.z(),
            intrinsics_.cy() + focal_px_ * camera_point.y() / camera_point.z()};
  }
  // Unit world direction of the ray through a pixel.
  Vec3 ray_direction(double u, double v) const;
  // World -> camera rotation: rows are the camera's right, down and forward axes.
  const Eigen::Matrix3d& rotation() const { return rotation_; }

 private:
  CameraIntrinsics intrinsics_;
  CameraPose pose_;
  double focal_px_;
  Eigen::Matrix3d rotation_;
};

// Pinhole image height of an object: h = f * H / d (pixels). Pure; used by the tests and by the
// distance estimate downstream.
constexpr double pinhole_height_px(double focal_px, double height_m, double distance_m) {
  return focal_px * height_m / distance_m;
}
// Its inverse: d = f * H / h (metres).
constexpr double pinhole_distance_m(double focal_px, double height_m, double height_px) {
  return focal_px * height_m / height_px;
}

}  // namespace digfleet::synth
