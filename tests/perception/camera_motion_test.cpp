#include "digfleet/perception/camera_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "digfleet/perception/front_end.hpp"
#include "digfleet/perception/tracker.hpp"
#include "digfleet/synth/clip.hpp"
#include "rendered_clip.hpp"
#include "stream_windows.hpp"

namespace digfleet::perception {
namespace {

// A frame with texture everywhere (smoothed noise, stretched to the full range), as a scene is.
cv::Mat textured_frame(int seed, cv::Size size = {320, 240}) {
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, {0, 0}, 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat frame;
  noise.convertTo(frame, CV_8UC3);
  return frame;
}

// A generated street scene at 640 x 480, nobody in it.
cv::Mat generated_scene() {
  synth::ClipRequest r;
  r.seed = 4;
  r.index = 7;
  r.gesture = synth::Gesture::kNull;
  r.null_activity = synth::NullActivity::kStanding;
  r.distance_m = 25.0;
  r.clutter = r.degradation = r.sensor = synth::Level::kNone;
  auto plan = synth::plan_clip(r, nullptr);
  EXPECT_TRUE(plan.ok());
  plan->conditions.camera_shake = false;
  return synth::render_clip_frame(*plan, 0).image.clone();
}

// The frame as a camera turned so that the scene moved by (dx, dy) pixels sees it.
cv::Mat moved(const cv::Mat& frame, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d shift(1, 0, dx, 0, 1, dy);
  cv::warpAffine(frame, out, shift, frame.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(SceneShift, MeasuresWhereAGeneratedSceneMovedToWithinAQuarterOfAPixel) {
  const CameraMotionConfig config;
  const cv::Mat frame = generated_scene();
  for (const cv::Point2d truth : {cv::Point2d(3.0, -2.0), cv::Point2d(-1.5, 0.5),
                                  cv::Point2d(0.0, 4.0), cv::Point2d(0.3, 0.2)}) {
    const cv::Point2d shift =
        scene_shift(camera_motion_image(frame, config),
                    camera_motion_image(moved(frame, truth.x, truth.y), config), config);
    EXPECT_NEAR(shift.x, truth.x, 0.25) << truth;
    EXPECT_NEAR(shift.y, truth.y, 0.25) << truth;
  }
}

TEST(SceneShift, IsNoneBetweenAFrameAndItself) {
  const CameraMotionConfig config;
  const cv::Mat image = camera_motion_image(textured_frame(2), config);
  const cv::Point2d shift = scene_shift(image, image, config);
  EXPECT_NEAR(shift.x, 0.0, 1e-6);
  EXPECT_NEAR(shift.y, 0.0, 1e-6);
}

TEST(SceneShift, IsNotTrustedWithoutTextureNorBetweenDifferentScenes) {
  const CameraMotionConfig config;
  const cv::Mat grey(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_EQ(scene_shift(camera_motion_image(grey, config),
                        camera_motion_image(moved(grey, 2, 1), config), config),
            cv::Point2d(0, 0));
  // A cut: two unrelated scenes have no common shift.
  EXPECT_EQ(scene_shift(camera_motion_image(textured_frame(3), config),
                        camera_motion_image(textured_frame(4), config), config),
            cv::Point2d(0, 0));
  // Frames of different sizes (a source that changed resolution) are not compared.
  EXPECT_EQ(scene_shift(camera_motion_image(textured_frame(3), config),
                        camera_motion_image(textured_frame(3, {160, 120}), config), config),
            cv::Point2d(0, 0));
}

TEST(ChainShifts, SumsEachFramesShiftFromTheOneBefore) {
  const std::vector<cv::Point2d> shifts = {{9, 9}, {1, 0}, {0.5, -1}, {-2, 0.25}};
  EXPECT_EQ(chain_shifts(shifts),
            (std::vector<cv::Point2d>{{0, 0}, {1, 0}, {1.5, -1}, {-0.5, -0.75}}));
  EXPECT_TRUE(chain_shifts({}).empty());
}

TEST(CameraOffsets, FollowAShakingCameraOverAWindow) {
  const CameraMotionConfig config;
  const cv::Mat scene = generated_scene();
  const std::vector<cv::Point2d> truth = {{0, 0},     {1.2, -0.6}, {2.5, 0.4},
                                          {0.8, 1.9}, {-1, 0},     {0.3, -1.2}};
  std::vector<cv::Mat> window;
  for (const auto& offset : truth) window.push_back(moved(scene, offset.x, offset.y));
  const auto offsets = camera_offsets(window, config);
  ASSERT_EQ(offsets.size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    // Each frame's quarter of a pixel, chained.
    EXPECT_NEAR(offsets[k].x, truth[k].x, 0.25 * double(k)) << "frame " << k;
    EXPECT_NEAR(offsets[k].y, truth[k].y, 0.25 * double(k)) << "frame " << k;
  }
  EXPECT_EQ(window_offsets(scene_shifts(window, config), config), offsets);
}

TEST(WindowOffsets, ChainAShakingWindowsShiftsAndLeaveAStillOneAlone) {
  CameraMotionConfig config;
  config.min_shake_px = 0.5;
  const std::vector<cv::Point2d> shaking = {{0, 0}, {1, 0}, {0, -1}, {-1, 0}};  // rms 1
  EXPECT_EQ(window_offsets(shaking, config), chain_shifts(shaking));
  const std::vector<cv::Point2d> still = {{0, 0}, {0.3, 0}, {0, -0.3}, {-0.3, 0.3}};  // rms 0.35
  EXPECT_EQ(window_offsets(still, config), std::vector<cv::Point2d>(4, cv::Point2d(0, 0)));
  // Shifts as large, all one way: a pan, or something large moving across the view.
  const std::vector<cv::Point2d> drifting = {{0, 0}, {1, 0}, {1, 0.2}, {0.8, -0.1}};
  EXPECT_EQ(window_offsets(drifting, config), std::vector<cv::Point2d>(4, cv::Point2d(0, 0)));
  config.min_shake_px = 0;
  EXPECT_EQ(window_offsets(still, config), chain_shifts(still));
  config.max_drift_ratio = 1;
  EXPECT_EQ(window_offsets(drifting, config), chain_shifts(drifting));
}

TEST(ShiftBoxes, MovesEachFramesBoxByItsOffsetAndKeepsMissingOnes) {
  const std::vector<std::optional<cv::Rect2d>> boxes = {cv::Rect2d(10, 20, 5, 8), std::nullopt,
                                                        cv::Rect2d(0, 0, 1, 1)};
  const std::vector<cv::Point2d> offsets = {{1, 2}, {5, 5}, {-0.5, 0.25}};
  const auto into_scene = shift_boxes(boxes, offsets, -1.0);
  EXPECT_EQ(into_scene[0], cv::Rect2d(9, 18, 5, 8));
  EXPECT_FALSE(into_scene[1]);
  EXPECT_EQ(into_scene[2], cv::Rect2d(0.5, -0.25, 1, 1));
  EXPECT_EQ(shift_boxes(into_scene, offsets, +1.0), boxes);
}

TEST(SteadyBoxesInScene, KeepAStillPersonWhereTheShakingCameraSeesThem) {
  // A person standing still, seen by a camera that shakes: every box moved by the camera's
  // offset. In the scene's coordinates they are one box, so the steady boxes are the boxes
  // themselves, where steady_boxes() alone fits a line through the shake.
  const cv::Rect2d still(100, 50, 20, 60);
  const std::vector<cv::Point2d> offsets = {{0, 0}, {3, -1}, {-2, 2}, {1, 0}, {4, 1}};
  std::vector<std::optional<cv::Rect2d>> boxes;
  for (const auto& o : offsets)
    boxes.emplace_back(cv::Rect2d(still.x + o.x, still.y + o.y, 20, 60));
  const auto steady = steady_boxes_in_scene(boxes, offsets);
  ASSERT_EQ(steady.size(), boxes.size());
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    ASSERT_TRUE(steady[k]);
    EXPECT_NEAR(steady[k]->x, boxes[k]->x, 1e-9) << "frame " << k;
    EXPECT_NEAR(steady[k]->y, boxes[k]->y, 1e-9) << "frame " << k;
  }
  EXPECT_NE(steady_boxes(boxes)[2]->x, boxes[2]->x);
  EXPECT_EQ(steady_boxes_in_scene(boxes, {}), steady_boxes(boxes));
}

// A generated person standing at 12 m, the same clip with and without the camera's shake.
std::pair<std::vector<cv::Mat>, std::vector<std::optional<cv::Rect2d>>> standing_clip(bool shake) {
  synth::ClipRequest r;
  r.seed = 4;
  r.index = 2;
  r.gesture = synth::Gesture::kNull;
  r.null_activity = synth::NullActivity::kStanding;
  r.distance_m = 12.0;
  r.clutter = r.degradation = r.sensor = synth::Level::kNone;
  r.frames = 32;
  auto plan = synth::plan_clip(r, nullptr);
  EXPECT_TRUE(plan.ok());
  plan->conditions.camera_shake = shake;
  auto clip = testing_support::render_with_boxes(*plan);
  return {std::move(clip.frames), std::move(clip.boxes)};
}

TEST(CameraMotion, TakesAGeneratedCamerasShakeOutOfTheFlow) {
  const auto [still, still_boxes] = standing_clip(false);
  const auto [shaken, shaken_boxes] = standing_clip(true);
  FrontEndConfig plain, compensated;
  compensated.camera_motion.compensate = true;
  const AppearanceMotionEmbedder embedder;
  const auto calm = known_boxes_to_tensor(still, still_boxes, embedder, plain);
  const auto shaking = known_boxes_to_tensor(shaken, shaken_boxes, embedder, plain);
  const auto steadied = known_boxes_to_tensor(shaken, shaken_boxes, embedder, compensated);
  ASSERT_TRUE(calm.ok() && shaking.ok() && steadied.ok());
  // The shake is most of the flow in the plain crops; taken out, what is left is about what a
  // still camera gives (the person breathes and sways).
  EXPECT_GT(shaking->mean_flow_px, 3 * calm->mean_flow_px);
  EXPECT_LT(steadied->mean_flow_px - calm->mean_flow_px,
            0.25 * (shaking->mean_flow_px - calm->mean_flow_px));
  // A still camera measures no motion, so compensating changes nothing there.
  const auto calm_compensated = known_boxes_to_tensor(still, still_boxes, embedder, compensated);
  ASSERT_TRUE(calm_compensated.ok());
  EXPECT_NEAR(calm_compensated->mean_flow_px, calm->mean_flow_px, 0.1 * calm->mean_flow_px);
}

TEST(CameraMotion, AStreamGivesTheTensorsOfItsWindowsBuiltOneByOne) {
  StreamingConfig config;
  config.window_frames = 20;
  config.stride = 6;
  config.crop_reuse_tolerance_px = 0;  // reused only for the identical square
  config.front_end.camera_motion.compensate = true;
  EXPECT_EQ(testing_support::expect_stream_gives_its_windows(standing_clip(true).first, config), 3);
}

}  // namespace
}  // namespace digfleet::perception
