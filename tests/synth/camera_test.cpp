#include "digfleet/synth/camera.hpp"

#include <gtest/gtest.h>

namespace digfleet::synth {
namespace {

TEST(Camera, DefaultFocalLengthMatchesTheDesignGeometry) {
  EXPECT_NEAR(CameraIntrinsics{}.focal_px(), 554.256, 1e-3);
}

TEST(Camera, PinholeHeightsMatchTheDesignTable) {
  const double f = CameraIntrinsics{}.focal_px();
  // DESIGN.md: a 1.7 m person is 471, 94, 47, 31 and 19 px tall at 2, 10, 20, 30 and 50 m.
  EXPECT_NEAR(pinhole_height_px(f, 1.7, 2), 471.1, 0.1);
  EXPECT_NEAR(pinhole_height_px(f, 1.7, 10), 94.2, 0.1);
  EXPECT_NEAR(pinhole_height_px(f, 1.7, 30), 31.4, 0.1);
  EXPECT_NEAR(pinhole_height_px(f, 1.7, 50), 18.8, 0.1);
  EXPECT_NEAR(pinhole_distance_m(f, 1.7, pinhole_height_px(f, 1.7, 23.0)), 23.0, 1e-12);
}

TEST(Camera, AxisPointProjectsToTheImageCentre) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.2, 0}, 0, 0, 0});
  const auto p = camera.project(camera.to_camera({0, 1.2, 10}));
  EXPECT_NEAR(p.x(), 320.0, 1e-9);
  EXPECT_NEAR(p.y(), 240.0, 1e-9);
  // The world's +x is the camera's left when it looks along +z with +y up.
  EXPECT_LT(camera.project(camera.to_camera({1, 1.2, 10})).x(), 320.0);
  // Higher points are higher in the image.
  EXPECT_LT(camera.project(camera.to_camera({0, 2.2, 10})).y(), 240.0);
}

TEST(Camera, RayDirectionInvertsProjectionForAnyPose) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{1, 0.8, -2}, 0.4, 0.15, 0.05});
  for (double u : {10.0, 320.0, 600.0}) {
    for (double v : {5.0, 240.0, 470.0}) {
      const Vec3 point = camera.pose().position + camera.ray_direction(u, v) * 7.5;
      const auto p = camera.project(camera.to_camera(point));
      EXPECT_NEAR(p.x(), u, 1e-9);
      EXPECT_NEAR(p.y(), v, 1e-9);
    }
  }
}

TEST(Camera, PositivePitchLooksDown) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.5, 0}, 0, 0.2, 0});
  EXPECT_LT(camera.ray_direction(320, 240).y(), 0.0);
}

}  // namespace
}  // namespace digfleet::synth
