#pragma once
// Robot cameras: a camera on a robot (height, field of view, resolution, frame rate). Visibility
// is geometric: a person is seen when inside the horizontal field of view and range and no wall or
// obstacle lies on the ray from the camera to the person. A visible person is rendered by
// digfleet_synth's FrameRenderer at the distance, bearing and relative facing the world gives,
// performing the gesture the person is making, in the camera's environment and lighting.
//
// Frames: the synthetic scene (floor, walls, furniture of the chosen environment) is the robot's
// view backdrop; it stays fixed in the camera frame, only the people move in it, which is what
// the recognizer needs (the person's geometry and motion), cheaply (the background is cast once).

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "digfleet/sim2d/world.hpp"
#include "digfleet/synth/renderer.hpp"
#include "digfleet/synth/scene.hpp"

namespace digfleet::sim2d {

struct RobotCameraConfig {
  double height_m = 1.0;             // m above the floor
  double pitch_rad = 0.0;            // positive tilts down
  double horizontal_fov_deg = 60.0;  // degrees
  int width_px = 640;
  int height_px = 480;
  double fps = 15.0;          // frames per simulated second
  double max_range_m = 60.0;  // m, farther people are not seen
  synth::Environment environment = synth::Environment::kCorridor;
  synth::Conditions conditions;  // lighting, clutter, degradation, sensor noise
  std::uint64_t seed = 1;        // scene and sensor noise
};

// Where a person is as this camera sees it.
struct PersonObservation {
  PersonId person;
  double distance_m = 0.0;           // horizontal, camera to person
  double bearing_rad = 0.0;          // from the optical axis, positive to the left
  double relative_facing_rad = 0.0;  // 0: faces the camera; positive: turned to its left
  bool in_field_of_view = false;     // within hfov / 2 and max range
  bool occluded = false;             // a wall or obstacle on the line of sight
  bool visible() const { return in_field_of_view && !occluded; }
};

// Pure geometry: the observation of a person at `person_pose` from a camera at `camera_pose`.
// Occlusion is not decided here (it needs the world).
PersonObservation observe_geometry(const Pose2D& camera_pose, const Pose2D& person_pose,
                                   double horizontal_fov_deg, double max_range_m);

// Observations of every person from a robot's camera, occlusion included.
Result<std::vector<PersonObservation>> observe_people(const World& world, RobotId robot,
                                                      const RobotCameraConfig& config);

struct CameraFrame {
  double time_s = 0.0;                          // world time of the frame
  int index = 0;                                // frame number of this camera's stream
  cv::Mat image;                                // CV_8UC3, BGR
  std::vector<PersonObservation> observations;  // every person, visible or not
  // Ground-truth image boxes of the visible people, in the order of `observations` filtered
  // to visible ones (box.visible false if the body projects outside the image).
  std::vector<std::pair<PersonId, synth::PersonBox>> boxes;
};

class RobotCamera {
 public:
  RobotCamera(RobotId robot, RobotCameraConfig config = {});
  ~RobotCamera();
  RobotCamera(RobotCamera&&) noexcept;
  RobotCamera& operator=(RobotCamera&&) noexcept;
  RobotCamera(const RobotCamera&) = delete;
  RobotCamera& operator=(const RobotCamera&) = delete;

  // The stream: returns a frame when the world's time has reached the next frame time (every
  // 1 / fps simulated seconds), otherwise nothing. Call it after each world step.
  Result<std::optional<CameraFrame>> capture(const World& world);
  // Renders the frame for the world's current state now, off the stream schedule.
  Result<CameraFrame> render_now(const World& world);

  RobotId robot() const;
  const RobotCameraConfig& config() const;
  double focal_px() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::sim2d
