#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "digfleet/sim2d/topdown.hpp"
#include "test_util.hpp"

namespace digfleet::sim2d {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("digfleet_sim2d_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

World small_scene() {
  MapDescription map = test::empty_room(10.0, 6.0);
  map.walls.push_back({"w", {5.0, 0.0}, {5.0, 3.0}, 0.2});
  map.circles.push_back({"c", {8.0, 1.0}, 0.4});
  map.polygons.push_back({"p", {{1, 4}, {2, 4}, {2, 5}, {1, 5}}});
  World world = test::make_world(map);
  EXPECT_TRUE(world.add_robot("r1", {2.0, 2.0, 0.0}, {}).ok());
  PersonSpec person;
  person.name = "ann";
  person.start = {7.0, 2.0, M_PI};
  person.gestures = {{0.0, synth::Gesture::kBeckoning}};
  EXPECT_TRUE(world.add_person(person).ok());
  return world;
}

TEST(TopDown, DrawsTheMapRobotsAndPeopleAtTheirPixels) {
  const World world = small_scene();
  TopDownConfig config;  // 30 px/m, 20 px margin
  TopDownOverlay overlay;
  overlay.paths.push_back(test::straight_path({2.0, 2.0}, {4.0, 5.0}, 0.8));
  overlay.goals.push_back({"r1", {4.0, 5.0, 0.0}});
  overlay.tokens = {"beckoning"};
  overlay.caption = "t = 0.0 s";
  overlay.inset = cv::Mat(120, 160, CV_8UC3, cv::Scalar(0, 255, 0));
  overlay.inset_label = "r1 camera";
  const cv::Mat image = render_topdown(world, overlay, config);
  EXPECT_EQ(image.cols, 10 * 30 + 40);
  EXPECT_EQ(image.rows, 6 * 30 + 40);
  const auto at = [&](Vec2 p) {
    const cv::Point2d px = topdown_pixel(world.map(), config, p);
    return image.at<cv::Vec3b>(static_cast<int>(px.y), static_cast<int>(px.x));
  };
  EXPECT_EQ(at({5.0, 1.5}), cv::Vec3b(60, 60, 60));    // wall
  EXPECT_EQ(at({8.0, 1.0}), cv::Vec3b(90, 120, 160));  // circle obstacle
  EXPECT_EQ(at({2.0, 1.85}), cv::Vec3b(200, 120, 0));  // robot 0's colour, off its heading line
  EXPECT_EQ(at({7.0, 2.0}), cv::Vec3b(40, 40, 200));   // person
  // The inset sits at the top right.
  EXPECT_EQ(image.at<cv::Vec3b>(40, image.cols - 30), cv::Vec3b(0, 255, 0));
}

TEST(TopDown, RecorderWritesNumberedPngFrames) {
  const auto dir = temp_dir("png");
  const World world = small_scene();
  Result<TopDownRecorder> recorder = TopDownRecorder::open(dir, 10.0);
  ASSERT_TRUE(recorder.ok()) << recorder.error().message;
  const cv::Mat frame = render_topdown(world, {});
  ASSERT_TRUE(recorder->write(frame).ok());
  ASSERT_TRUE(recorder->write(frame).ok());
  EXPECT_EQ(recorder->frames_written(), 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_000000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_000001.png"));
  const Status wrong = recorder->write(cv::Mat(10, 10, CV_8UC3));
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message, dir.string() + ": frame 2 differs in size from the first");
  std::filesystem::remove_all(dir);
}

class VideoRecorder : public ::testing::TestWithParam<const char*> {};

TEST_P(VideoRecorder, WritesAVideoThatReadsBack) {
  const auto dir = temp_dir("video");
  const auto path = dir / (std::string("view") + GetParam());
  const World world = small_scene();
  {
    Result<TopDownRecorder> recorder = TopDownRecorder::open(path, 10.0);
    ASSERT_TRUE(recorder.ok());
    const cv::Mat frame = render_topdown(world, {});
    for (int i = 0; i < 5; ++i) {
      const Status s = recorder->write(frame);
      ASSERT_TRUE(s.ok()) << s.error().message;
    }
  }
  cv::VideoCapture capture(path.string());
  ASSERT_TRUE(capture.isOpened());
  EXPECT_EQ(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_COUNT)), 5);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Formats, VideoRecorder, ::testing::Values(".avi", ".mp4"),
                         [](const auto& info) { return std::string(info.param).substr(1); });

}  // namespace
}  // namespace digfleet::sim2d
