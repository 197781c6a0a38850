#include "digfleet/synth/dataset.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../support/temp_dir.hpp"

namespace digfleet::synth {
namespace {

namespace fs = std::filesystem;

using testing_support::TempDir;

DatasetOptions tiny(const fs::path& out) {
  DatasetOptions o;
  o.out = out;
  o.clips = 3;
  o.seed = 9;
  o.frames = 10;
  o.intrinsics.width_px = 160;
  o.intrinsics.height_px = 120;
  return o;
}

TEST(Dataset, WritesDecodableVideosAndAManifestWithTheDesignKeys) {
  TempDir dir;
  DatasetOptions o = tiny(dir.path() / "set");
  o.threads = 2;
  auto summary = write_dataset(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->clips, 3);
  EXPECT_EQ(summary->frames, 30);
  std::ifstream manifest(o.out / "manifest.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(manifest, line)) {
    const auto entry = nlohmann::json::parse(line);
    for (const char* key :
         {"video", "label", "label_id", "distance_m", "environment", "lighting", "clutter",
          "degradation", "performer", "handedness", "fps", "frames", "seed", "boxes", "segments"}) {
      EXPECT_TRUE(entry.contains(key)) << key;
    }
    EXPECT_EQ(entry["label_id"].get<int>(), lines);  // classes balanced by index
    EXPECT_EQ(entry["boxes"].size(), 10u);
    EXPECT_EQ(entry["fps"].get<double>(), 21.0);
    cv::VideoCapture video((o.out / entry["video"].get<std::string>()).string());
    ASSERT_TRUE(video.isOpened());
    int frames = 0;
    cv::Mat frame;
    while (video.read(frame)) {
      EXPECT_EQ(frame.cols, 160);
      EXPECT_EQ(frame.rows, 120);
      ++frames;
    }
    EXPECT_EQ(frames, 10);
    ++lines;
  }
  EXPECT_EQ(lines, 3);
}

TEST(Dataset, OutputDoesNotDependOnTheThreadCount) {
  TempDir dir;
  DatasetOptions a = tiny(dir.path() / "a"), b = tiny(dir.path() / "b");
  a.threads = 1;
  b.threads = 2;
  ASSERT_TRUE(write_dataset(a).ok());
  ASSERT_TRUE(write_dataset(b).ok());
  for (int i = 0; i < 3; ++i) {
    const std::string name = "clips/train_00000" + std::to_string(i) + ".avi";
    std::ifstream fa(a.out / name, std::ios::binary), fb(b.out / name, std::ios::binary);
    const std::string ba((std::istreambuf_iterator<char>(fa)), {}),
        bb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_FALSE(ba.empty());
    EXPECT_EQ(ba, bb) << name;
  }
}

struct BadOptionCase {
  const char* name;
  std::function<void(DatasetOptions&)> change;
  const char* message_start;
};

void PrintTo(const BadOptionCase& c, std::ostream* os) {
  *os << c.name;
}

class DatasetRejects : public ::testing::TestWithParam<BadOptionCase> {};

TEST_P(DatasetRejects, WithAClearErrorAndWritesNothing) {
  TempDir dir;
  DatasetOptions o = tiny(dir.path() / "out");
  GetParam().change(o);
  auto result = write_dataset(o);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message.rfind(GetParam().message_start, 0), 0u)
      << result.error().message;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "manifest.jsonl"));
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "clips"));
}

INSTANTIATE_TEST_SUITE_P(
    BadOptions, DatasetRejects,
    ::testing::Values(
        BadOptionCase{"NegativeClipCount", [](DatasetOptions& o) { o.clips = -3; },
                      "--clips must be at least 1 (got -3)"},
        BadOptionCase{"MinDistanceAboveMax", [](DatasetOptions& o) { o.min_distance_m = 40; },
                      "--min-distance 40 m is above --max-distance 30 m"},
        BadOptionCase{"SequenceOfTwo", [](DatasetOptions& o) { o.sequence_length = 2; },
                      "--sequence must be 3, 4 or 5"},
        BadOptionCase{"CutWithoutSequence", [](DatasetOptions& o) { o.cut_frames = 84; },
                      "--cut-frames 84 needs --sequence and a positive length"},
        BadOptionCase{"IndoorSunlight",
                      [](DatasetOptions& o) {
                        o.environment = Environment::kCorridor;
                        o.lighting = Lighting::kBrightSunlight;
                      },
                      "--lighting bright-sunlight needs an outdoor --environment"},
        BadOptionCase{"MissingMocapFolder",
                      [](DatasetOptions& o) { o.mocap_dir = "/nonexistent/mocap"; },
                      "--mocap /nonexistent/mocap: folder not found"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Dataset, RefusesANonEmptyFolderWithoutForceAndKeepsItsFiles) {
  TempDir dir;
  std::ofstream(dir.path() / "notes.txt") << "keep me";
  DatasetOptions o = tiny(dir.path());
  auto result = write_dataset(o);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("folder is not empty (use --force to write into it)"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir.path() / "clips"));
  std::ifstream notes(dir.path() / "notes.txt");
  std::string text;
  std::getline(notes, text);
  EXPECT_EQ(text, "keep me");
  o.force = true;
  EXPECT_TRUE(write_dataset(o).ok());
  EXPECT_TRUE(fs::exists(dir.path() / "clips/train_000002.avi"));
  o.clips = 1;  // a smaller rewrite leaves no stale clip behind, and the user's file alone
  EXPECT_TRUE(write_dataset(o).ok());
  EXPECT_TRUE(fs::exists(dir.path() / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir.path() / "manifest.jsonl"));
  EXPECT_TRUE(fs::exists(dir.path() / "clips/train_000000.avi"));
  EXPECT_FALSE(fs::exists(dir.path() / "clips/train_000002.avi"));
}

TEST(Dataset, RefusesAnOutputUnderAFile) {
  TempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  DatasetOptions o = tiny(dir.path() / "file" / "out");
  auto result = write_dataset(o);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("cannot be created"), std::string::npos)
      << result.error().message;
}

TEST(Preview, WritesAContactSheetOfEveryClass) {
  TempDir dir;
  PreviewOptions options;
  options.distances_m = {5, 25};
  options.cell_width_px = 160;
  const fs::path png = dir.path() / "preview.png";
  ASSERT_TRUE(write_preview(png, options).ok());
  const cv::Mat sheet = cv::imread(png.string());
  EXPECT_EQ(sheet.cols, 320);
  EXPECT_EQ(sheet.rows, 13 * (120 + 18));
}

}  // namespace
}  // namespace digfleet::synth
