#pragma once
// The frame renderer: one call that sim2d's robot cameras and the dataset writer share. Given
// the scene, the camera, the conditions and who is doing what at time t, it returns the RGB frame
// the camera sees and each actor's ground-truth box.
//
// How it works (see DESIGN.md, "Camera geometry at hyper range"): the static background is ray
// cast once per camera pose (fog and defocus applied by per-pixel depth); each actor is a set of
// shaded tapered capsules rasterized into a supersampled layer around its projected box and
// area-averaged down, so that a 2 px hand at 30 m has the partial-pixel coverage a real sensor
// records. Then come optical blur, exposure, sensor noise, gamma and compression.

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "digfleet/synth/camera.hpp"
#include "digfleet/synth/motion.hpp"
#include "digfleet/synth/scene.hpp"

namespace digfleet::synth {

// Where an actor's body frame sits in the world at t = 0.
struct Placement {
  Vec3 position{0, 0, 10};  // floor point under the pelvis (world metres)
  double yaw_rad = 0.0;     // the body's +z in the world is (sin yaw, 0, cos yaw)
};

// Yaw that makes a body at `position` face a camera at `camera_position` (radians).
double facing_yaw(const Vec3& position, const Vec3& camera_position);

struct Actor {
  PerformerTraits traits;
  Skeleton skeleton;
  Placement placement;
  std::shared_ptr<const Motion> motion;
};

// An actor's ground-truth box in the image (pixels, top-left origin).
struct PersonBox {
  bool visible = false;  // some of the body projects inside the image, in front of the camera
  bool clipped = false;  // the full box extends past the image border and was cut to it
  double x = 0, y = 0, width = 0, height = 0;
  double distance_m = 0;  // horizontal distance from the camera to the actor
};

struct RenderedFrame {
  cv::Mat image;                 // CV_8UC3, BGR, sRGB encoded
  std::vector<PersonBox> boxes;  // one per actor passed to render(), in order
};

struct RendererOptions {
  int min_supersample = 2;                     // per axis
  int max_supersample = 6;                     // per axis
  double target_supersampled_height_px = 160;  // a person is rasterized at least this tall
  double frame_period_s = 1.0 / 21.0;          // for motion blur and flicker
  // Replaces the physical parameters of conditions.degradation (tests, calibration sweeps).
  std::optional<DegradationParameters> degradation_override;
};

class FrameRenderer {
 public:
  FrameRenderer(Scene scene, const Camera& camera, Conditions conditions, std::uint64_t seed,
                RendererOptions options = {});
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // Renders the frame at time t (seconds). Deterministic in (construction, t, frame_index).
  RenderedFrame render(std::span<const Actor> actors, double t_s, int frame_index);

  // Moves the camera; the background is cast again only when the pose changed.
  void set_camera(const Camera& camera);
  const Camera& camera() const;
  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Beer-Lambert transmission and the observed intensity through fog (pure):
// I = J e^(-beta d) + A (1 - e^(-beta d)).
double fog_transmission(double beta_per_m, double distance_m);
double fogged_intensity(double scene_radiance, double airlight, double beta_per_m,
                        double distance_m);

// Thin-lens circle of confusion diameter on the sensor, in pixels, for a point at distance d
// when the lens (focal length f, f-number N) is focused at d_f; pixel pitch in millimetres.
double circle_of_confusion_px(double focal_length_mm, double f_number, double focus_distance_m,
                              double distance_m, double pixel_pitch_mm);

}  // namespace digfleet::synth
