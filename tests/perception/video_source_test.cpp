#include "digfleet/perception/video_source.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
using testing_support::TempDir;

const fs::path kVideos = fs::path(DIGFLEET_SHARED_DIR) / "data/video";

TEST(VideoFile, DecodesAGeneratedClipWithItsFrameRateAndSize) {
  TempDir dir;
  const fs::path data = testing_support::write_clips(dir.path(), 1, 12);
  auto source = open_video_file(data / "clips/train_000000.avi");
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_EQ((*source)->fps(), 21.0);
  EXPECT_EQ((*source)->size(), cv::Size(160, 120));
  auto frames = read_all(**source);
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  ASSERT_EQ(frames->size(), 12u);
  EXPECT_EQ(frames->back().index, 11);
  EXPECT_NEAR(frames->back().time_s, 11 / 21.0, 1e-12);
}

TEST(VideoFile, DecodesTheRealH264Clips) {
  for (const char* name : {"asl-want.mkv", "asl-again.mkv"}) {
    auto source = open_video_file(kVideos / name);
    ASSERT_TRUE(source.ok()) << source.error().message;
    auto frames = read_all(**source);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    EXPECT_GT(frames->size(), 10u) << name;
    EXPECT_GT((*source)->fps(), 1.0);
  }
}

TEST(VideoFile, ReportsAMissingFile) {
  auto source = open_video_file("/nonexistent/clip.avi");
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, "/nonexistent/clip.avi: video file not found");
}

TEST(VideoFile, ReportsAnEmptyFile) {
  TempDir dir;
  std::ofstream(dir.path() / "empty.avi").close();
  auto source = open_video_file(dir.path() / "empty.avi");
  ASSERT_FALSE(source.ok());
  const std::string expected = (dir.path() / "empty.avi").string();
  EXPECT_EQ(source.error().message.substr(0, expected.size()), expected);
  EXPECT_EQ(source.error().message.substr(expected.size()), ": video file is empty");
}

TEST(VideoFile, ReportsACorruptFile) {
  TempDir dir;
  std::ofstream out(dir.path() / "noise.avi", std::ios::binary);
  for (int i = 0; i < 20000; ++i) out.put(static_cast<char>((i * 7919) % 251));
  out.close();
  auto source = open_video_file(dir.path() / "noise.avi");
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("noise.avi: cannot decode video"), std::string::npos)
      << source.error().message;
}

TEST(VideoFile, ReportsATruncatedFileAtTheFrameWhereItEnds) {
  TempDir dir;
  const fs::path data = testing_support::write_clips(dir.path(), 1, 20);
  const fs::path clip = data / "clips/train_000000.avi";
  // Keep the header and about half of the frames; the index at the end is lost.
  const auto size = fs::file_size(clip);
  fs::resize_file(clip, size / 2);
  auto source = open_video_file(clip);
  if (!source.ok()) {
    EXPECT_NE(source.error().message.find(clip.string()), std::string::npos);
    return;  // also acceptable: refused at open, naming the file
  }
  auto frames = read_all(**source);
  ASSERT_FALSE(frames.ok()) << "a truncated file must not read as a short clean one";
  EXPECT_NE(frames.error().message.find("truncated or corrupt at frame"), std::string::npos)
      << frames.error().message;
}

TEST(ImageFolder, ReadsImagesInNameOrder) {
  TempDir dir;
  for (int i = 0; i < 3; ++i) {
    cv::Mat image(40, 30, CV_8UC3, cv::Scalar(i * 50, 0, 0));
    std::string name = "f0.png";
    name[1] = static_cast<char>('0' + i);
    cv::imwrite((dir.path() / name).string(), image);
  }
  auto source = open_image_folder(dir.path(), 10.0);
  ASSERT_TRUE(source.ok()) << source.error().message;
  auto frames = read_all(**source);
  ASSERT_TRUE(frames.ok());
  ASSERT_EQ(frames->size(), 3u);
  EXPECT_EQ((*frames)[2].image.at<cv::Vec3b>(0, 0)[0], 100);
  EXPECT_NEAR((*frames)[2].time_s, 0.2, 1e-12);
  EXPECT_FALSE(open_image_folder(dir.path() / "none").ok());
}

TEST(PushedFrames, DeliversPushedFramesInOrderAndRejectsWrongSizes) {
  PushedFrameSource source({8, 6}, 21.0, "robot-1 camera");
  EXPECT_TRUE(source.push(cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)), 0.5).ok());
  EXPECT_TRUE(source.push(cv::Mat(6, 8, CV_8UC3, cv::Scalar(4, 5, 6)), 0.55).ok());
  const Status wrong = source.push(cv::Mat(5, 8, CV_8UC3), 0.6);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message, "robot-1 camera: pushed frame is not 8x6 BGR");
  auto a = source.next(), b = source.next(), c = source.next();
  ASSERT_TRUE(a.ok() && a->has_value() && b->has_value());
  EXPECT_EQ((**a).index, 0);
  EXPECT_EQ((**b).time_s, 0.55);
  EXPECT_FALSE(c->has_value());
}

}  // namespace
}  // namespace digfleet::perception
