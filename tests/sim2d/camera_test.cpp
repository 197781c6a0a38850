#include <gtest/gtest.h>

#include <cmath>

#include "digfleet/sim2d/camera.hpp"
#include "digfleet/synth/camera.hpp"
#include "test_util.hpp"

namespace digfleet::sim2d {
namespace {

PersonSpec standing(const std::string& name, Pose2D pose) {
  PersonSpec spec;
  spec.name = name;
  spec.start = pose;
  return spec;
}

TEST(CameraGeometry, BearingDistanceAndRelativeFacing) {
  const PersonObservation ahead =
      observe_geometry({0, 0, 0}, {10, 0, M_PI}, 60.0, 60.0);  // faces the camera
  EXPECT_DOUBLE_EQ(ahead.distance_m, 10.0);
  EXPECT_DOUBLE_EQ(ahead.bearing_rad, 0.0);
  EXPECT_NEAR(ahead.relative_facing_rad, 0.0, 1e-12);
  EXPECT_TRUE(ahead.in_field_of_view);
  const PersonObservation left = observe_geometry({0, 0, 0}, {3, 3, 0}, 120.0, 60.0);
  EXPECT_NEAR(left.bearing_rad, M_PI / 4, 1e-12);
  // Facing +x; the camera is towards -135 degrees: the person is turned 135 degrees to its left.
  EXPECT_NEAR(left.relative_facing_rad, 3 * M_PI / 4, 1e-12);
  EXPECT_FALSE(observe_geometry({0, 0, 0}, {3, 3, 0}, 60.0, 60.0).in_field_of_view);   // 45 > 30
  EXPECT_FALSE(observe_geometry({0, 0, 0}, {-5, 0, 0}, 60.0, 60.0).in_field_of_view);  // behind
  EXPECT_FALSE(observe_geometry({0, 0, 0}, {70, 0, 0}, 60.0, 60.0).in_field_of_view);  // range
}

TEST(RobotCamera, AWallBetweenRobotAndPersonHidesThePerson) {
  MapDescription map = test::empty_room();
  map.walls.push_back({"screen", {5.0, 3.0}, {5.0, 7.0}, 0.1});
  World world = test::make_world(map);
  const RobotId robot = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
  const PersonId hidden = world.add_person(standing("hidden", {8.0, 5.0, M_PI})).value();
  // Bearing atan(4.3 / 8) = 28.3 degrees (inside the 60 degree view); the line of sight passes
  // x = 5 at y = 7.15, beyond the wall's end (7.05 with its thickness).
  const PersonId seen = world.add_person(standing("seen", {9.0, 9.3, M_PI})).value();
  const Result<std::vector<PersonObservation>> observations =
      observe_people(world, robot, RobotCameraConfig{});
  ASSERT_TRUE(observations.ok());
  ASSERT_EQ(observations->size(), 2u);
  const PersonObservation& h = (*observations)[0];
  EXPECT_TRUE(h.person == hidden);
  EXPECT_TRUE(h.in_field_of_view);
  EXPECT_TRUE(h.occluded);
  EXPECT_FALSE(h.visible());
  const PersonObservation& s = (*observations)[1];
  EXPECT_TRUE(s.person == seen);
  EXPECT_TRUE(s.visible());
}

TEST(RobotCamera, RenderedPersonHeightMatchesThePinholeModel) {
  World world = test::make_world(test::empty_room(40.0, 10.0));
  const RobotId robot = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
  const PersonId near = world.add_person(standing("near", {5.0, 5.8, M_PI})).value();
  const PersonId far = world.add_person(standing("far", {13.0, 4.0, M_PI})).value();
  RobotCameraConfig config;
  config.height_m = 1.0;
  config.pitch_rad = 0.0;
  RobotCamera camera(robot, config);
  const Result<CameraFrame> frame = camera.render_now(world);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_EQ(frame->image.cols, 640);
  EXPECT_EQ(frame->image.rows, 480);
  ASSERT_EQ(frame->boxes.size(), 2u);
  for (const auto& [id, box] : frame->boxes) {
    const PersonState person = world.person(id).value();
    const RobotState r = world.robot(robot).value();
    const double d = std::hypot(person.pose.x - r.pose.x, person.pose.y - r.pose.y);
    ASSERT_TRUE(box.visible);
    EXPECT_NEAR(box.distance_m, d, 0.05);
    // h = f H / z with z = d cos(bearing) the depth along the optical axis. 8 %: the box bounds
    // the drawn body (head and limb radii, shoes), not the skeleton's height alone (synth's own
    // renderer test allows 10 %).
    const double bearing = std::atan2(person.pose.y - r.pose.y, person.pose.x - r.pose.x);
    const double expected =
        synth::pinhole_height_px(camera.focal_px(), person.height_m, d * std::cos(bearing));
    EXPECT_NEAR(box.height, expected, 0.08 * expected) << person.name;
  }
  // The nearer person is on the left (+y is left of a robot facing +x), the farther on the right.
  EXPECT_TRUE(frame->boxes[0].first == near);
  EXPECT_LT(frame->boxes[0].second.x + frame->boxes[0].second.width / 2, 320.0);
  EXPECT_TRUE(frame->boxes[1].first == far);
  EXPECT_GT(frame->boxes[1].second.x + frame->boxes[1].second.width / 2, 320.0);
}

TEST(RobotCamera, StreamsFramesAtTheCameraFrameRate) {
  World world = test::make_world(test::empty_room());
  const RobotId robot = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
  PersonSpec person = standing("ann", {6.0, 5.0, M_PI});
  person.gestures = {{0.0, synth::Gesture::kStop}};
  ASSERT_TRUE(world.add_person(person).ok());
  RobotCameraConfig config;
  config.width_px = 160;
  config.height_px = 120;
  config.fps = 15.0;
  RobotCamera camera(robot, config);
  std::vector<int> indices;
  for (int i = 0; i <= 60; ++i) {  // t = 0 .. 1 s
    Result<std::optional<CameraFrame>> frame = camera.capture(world);
    ASSERT_TRUE(frame.ok());
    if (frame->has_value()) {
      indices.push_back((*frame)->index);
      EXPECT_NEAR((*frame)->time_s, (*frame)->index / 15.0, 1.0 / 60 + 1e-9);
      ASSERT_EQ((*frame)->boxes.size(), 1u);
      EXPECT_TRUE((*frame)->boxes[0].second.visible);
    }
    world.step();
  }
  ASSERT_EQ(indices.size(), 16u);  // frames 0..15 at t = k / 15 s
  for (std::size_t k = 0; k < indices.size(); ++k) EXPECT_EQ(indices[k], static_cast<int>(k));
}

TEST(RobotCamera, AVisiblePersonIsDrawnInsideTheirBoxAndAHiddenOneIsNot) {
  MapDescription map = test::empty_room();
  map.walls.push_back({"screen", {5.0, 6.5}, {5.0, 9.0}, 0.1});
  RobotCameraConfig config;
  config.width_px = 320;
  config.height_px = 240;
  const auto frame_of = [&](bool with_person, Pose2D where) {
    World world = test::make_world(map);
    const RobotId robot = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
    if (with_person) {
      EXPECT_TRUE(world.add_person(standing("ann", where)).ok());
    }
    RobotCamera camera(robot, config);
    return camera.render_now(world).value();
  };
  const CameraFrame empty = frame_of(false, {});
  const CameraFrame seen = frame_of(true, {7.0, 5.0, M_PI});
  ASSERT_EQ(seen.boxes.size(), 1u);
  const synth::PersonBox& box = seen.boxes[0].second;
  const cv::Rect roi(static_cast<int>(box.x), static_cast<int>(box.y), static_cast<int>(box.width),
                     static_cast<int>(box.height));
  // Mean absolute difference over the box, per channel (0..255): the body covers much of it.
  const double diff = cv::norm(seen.image(roi), empty.image(roi), cv::NORM_L1) / (3.0 * roi.area());
  EXPECT_GT(diff, 10.0);
  // Behind the screen (the line of sight crosses x = 5 at y = 7.4): nothing is drawn.
  const CameraFrame hidden = frame_of(true, {9.0, 9.0, M_PI});
  EXPECT_TRUE(hidden.boxes.empty());
  ASSERT_EQ(hidden.observations.size(), 1u);
  EXPECT_TRUE(hidden.observations[0].occluded);
  EXPECT_EQ(cv::norm(hidden.image, empty.image, cv::NORM_L1), 0.0);
}

TEST(RobotCamera, SameWorldStateRendersTheSameFrame) {
  World world = test::make_world(test::empty_room());
  const RobotId robot = world.add_robot("r1", {1.0, 5.0, 0.0}, {}).value();
  ASSERT_TRUE(world.add_person(standing("ann", {7.0, 5.5, M_PI})).ok());
  RobotCameraConfig config;
  config.width_px = 160;
  config.height_px = 120;
  RobotCamera a(robot, config);
  RobotCamera b(robot, config);
  const cv::Mat fa = a.render_now(world).value().image;
  const cv::Mat fb = b.render_now(world).value().image;
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace digfleet::sim2d
