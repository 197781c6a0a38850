#include "digfleet/synth/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

namespace digfleet::synth {
namespace {

Actor standing_actor(double distance_m, int performer = 21) {
  Actor actor;
  actor.traits = performer_traits(performer);
  actor.skeleton = make_skeleton(actor.traits);
  actor.placement.position = {0, 0, distance_m};
  actor.placement.yaw_rad = facing_yaw(actor.placement.position, {0, 1, 0});
  GestureStyle style;
  style.idle_motion = false;
  style.null_activity = NullActivity::kStanding;
  actor.motion = std::make_shared<GestureMotion>(actor.skeleton, Gesture::kNull, style);
  return actor;
}

Scene plain_scene(std::uint64_t seed = 3, Lighting lighting = Lighting::kOvercast) {
  SceneRequest request;
  request.environment = Environment::kParkingLot;
  request.lighting = lighting;
  request.seed = seed;
  return make_scene(request);
}

double srgb_to_linear(double s) {
  s /= 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

class BoxHeight : public ::testing::TestWithParam<double> {};

// The ground-truth box height follows the pinhole model f * H / d.
TEST_P(BoxHeight, MatchesThePinholeModelWithinTenPercent) {
  const double d = GetParam();
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.0, 0}, 0, 0, 0});
  FrameRenderer renderer(plain_scene(), camera, Conditions{}, 9);
  const std::array<Actor, 1> actors = {standing_actor(d)};
  const RenderedFrame frame = renderer.render(actors, 0.0, 0);
  const PersonBox& box = frame.boxes.at(0);
  ASSERT_TRUE(box.visible);
  EXPECT_FALSE(box.clipped);
  const double expected = pinhole_height_px(camera.focal_px(), actors[0].traits.height_m, d);
  EXPECT_NEAR(box.height / expected, 1.0, 0.10)
      << "d=" << d << " box=" << box.height << " model=" << expected;
  EXPECT_NEAR(box.distance_m, d, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Distances, BoxHeight, ::testing::Values(5.0, 10.0, 20.0, 30.0),
                         [](const auto& info) {
                           return std::to_string(static_cast<int>(info.param)) + "m";
                         });

TEST(BoxHeight, ATallPersonAtTwoMetresOverflowsAndIsClipped) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.0, 0}, 0, 0, 0});
  FrameRenderer renderer(plain_scene(), camera, Conditions{}, 9);
  const std::array<Actor, 1> actors = {standing_actor(2.0)};
  const PersonBox box = renderer.render(actors, 0.0, 0).boxes.at(0);
  ASSERT_TRUE(box.visible);
  // A camera 1 m up sees 0.13..1.87 m of height at 2 m: the feet are cut off by the bottom edge.
  EXPECT_TRUE(box.clipped);
  EXPECT_EQ(box.y + box.height, 480.0);
  EXPECT_LT(box.height, pinhole_height_px(camera.focal_px(), actors[0].traits.height_m, 2.0));
}

TEST(BoxHeight, APersonBehindTheCameraIsNotVisible) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.0, 0}, 0, 0, 0});
  FrameRenderer renderer(plain_scene(), camera, Conditions{}, 9);
  const std::array<Actor, 1> actors = {standing_actor(-5.0)};
  EXPECT_FALSE(renderer.render(actors, 0.0, 0).boxes.at(0).visible);
}

TEST(BeerLambert, PureFunctionsFollowTheLaw) {
  EXPECT_DOUBLE_EQ(fog_transmission(0.0, 100.0), 1.0);
  EXPECT_NEAR(fog_transmission(0.05, 20.0), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(fogged_intensity(0.2, 0.8, 0.05, 20.0),
              0.2 * std::exp(-1.0) + 0.8 * (1 - std::exp(-1.0)), 1e-15);
  EXPECT_NEAR(fogged_intensity(0.2, 0.8, 10.0, 100.0), 0.8, 1e-12);
}

// Measures the linear intensity at the middle of the torso (the person is rendered twice,
// with and without fog) and checks that (L_fog - A) / (L_clear - A) = exp(-beta d).
TEST(BeerLambert, FogLowersPersonContrastAsPredictedWithDistance) {
  const double beta = 0.05;
  double previous_transmission = 1.0;
  for (double d : {6.0, 12.0}) {
    RendererOptions clear_options, fog_options;
    DegradationParameters fog;
    fog.fog_beta_per_m = beta;
    fog_options.degradation_override = fog;
    clear_options.degradation_override = DegradationParameters{};
    Conditions quiet;
    const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.0, 0}, 0, 0, 0});
    // Indoor-style light: exposure 1 and contrast 1, so output is linear in radiance.
    FrameRenderer clear(plain_scene(3, Lighting::kIndoorControlled), camera, quiet, 1,
                        clear_options);
    FrameRenderer foggy(plain_scene(3, Lighting::kIndoorControlled), camera, quiet, 1, fog_options);
    const std::array<Actor, 1> actors = {standing_actor(d, 40)};
    const RenderedFrame a = clear.render(actors, 0.0, 0), b = foggy.render(actors, 0.0, 0);
    const PersonBox box = a.boxes[0];
    const cv::Point torso(static_cast<int>(box.x + box.width / 2),
                          static_cast<int>(box.y + box.height * 0.35));
    const cv::Rect patch(torso.x - 1, torso.y - 1, 3, 3);
    const cv::Scalar ca = cv::mean(a.image(patch)), cb = cv::mean(b.image(patch));
    const Rgb air = foggy.scene().light.airlight;
    const double air_g = air.g;
    const double clear_g = srgb_to_linear(ca[1]), fog_g = srgb_to_linear(cb[1]);
    const double measured = (fog_g - air_g) / (clear_g - air_g);
    EXPECT_NEAR(measured, std::exp(-beta * d), 0.06) << "d=" << d;
    EXPECT_LT(measured, previous_transmission);
    previous_transmission = measured;
  }
}

TEST(ThinLens, CircleOfConfusionVanishesAtTheFocusDistance) {
  EXPECT_NEAR(circle_of_confusion_px(4.0, 2.0, 5.0, 5.0, 0.0075), 0.0, 1e-12);
  EXPECT_GT(circle_of_confusion_px(4.0, 2.0, 5.0, 1.0, 0.0075),
            circle_of_confusion_px(4.0, 2.0, 5.0, 3.0, 0.0075));
  EXPECT_EQ(circle_of_confusion_px(4.0, 2.0, 0.0, 3.0, 0.0075), 0.0);
}

// Far away a hand is a couple of pixels: supersampling gives partial coverage, so the person's
// edge pixels take values between the person's and the background's rather than two levels.
TEST(Supersampling, FarPersonHasPartialPixelCoverage) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.0, 0}, 0, 0, 0});
  RendererOptions options;
  options.degradation_override = DegradationParameters{};
  FrameRenderer renderer(plain_scene(), camera, Conditions{}, 2, options);
  const std::array<Actor, 1> actors = {standing_actor(30.0)};
  const RenderedFrame frame = renderer.render(actors, 0.0, 0);
  const PersonBox box = frame.boxes[0];
  cv::Mat grey;
  cv::cvtColor(frame.image(cv::Rect(static_cast<int>(box.x), static_cast<int>(box.y),
                                    static_cast<int>(std::ceil(box.width)),
                                    static_cast<int>(std::ceil(box.height)))),
               grey, cv::COLOR_BGR2GRAY);
  std::set<int> levels(grey.begin<std::uint8_t>(), grey.end<std::uint8_t>());
  EXPECT_GT(levels.size(), 20u);
  EXPECT_NEAR(box.height, pinhole_height_px(camera.focal_px(), actors[0].traits.height_m, 30.0),
              3.0);
}

TEST(Renderer, SameInputsGiveTheSameBytes) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.1, 0}, 0, 0.05, 0});
  Conditions harsh{Lighting::kSuddenChange, Level::kSevere, Level::kModerate, Level::kModerate,
                   true};
  FrameRenderer a(plain_scene(5), camera, harsh, 77), b(plain_scene(5), camera, harsh, 77);
  const std::array<Actor, 1> actors = {standing_actor(8.0)};
  for (int i = 0; i < 3; ++i) {
    const cv::Mat fa = a.render(actors, i / 21.0, i).image,
                  fb = b.render(actors, i / 21.0, i).image;
    EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0) << "frame " << i;
  }
  FrameRenderer c(plain_scene(5), camera, harsh, 78);
  EXPECT_GT(cv::norm(a.render(actors, 0.0, 0).image, c.render(actors, 0.0, 0).image, cv::NORM_L1),
            0.0);
}

TEST(Renderer, MovingTheCameraRecastsTheBackground) {
  const Camera camera(CameraIntrinsics{}, CameraPose{{0, 1.1, 0}, 0, 0, 0});
  FrameRenderer renderer(plain_scene(5), camera, Conditions{}, 1);
  const std::array<Actor, 1> actors = {standing_actor(8.0)};
  const cv::Mat before = renderer.render(actors, 0, 0).image;
  renderer.set_camera(Camera(CameraIntrinsics{}, CameraPose{{0.5, 1.1, 0}, 0.3, 0, 0}));
  const RenderedFrame after = renderer.render(actors, 0, 0);
  EXPECT_GT(cv::norm(before, after.image, cv::NORM_L1), 1e5);
  EXPECT_GT(after.boxes[0].x, 320.0);  // the camera turned left, the person moved right
}

}  // namespace
}  // namespace digfleet::synth
