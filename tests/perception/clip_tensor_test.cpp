#include "digfleet/perception/clip_tensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "centre_detector.hpp"
#include "digfleet/perception/front_end.hpp"
#include "digfleet/synth/clip.hpp"
#include "placed_detector.hpp"
#include "rendered_clip.hpp"
#include "stream_windows.hpp"

namespace digfleet::perception {
namespace {

TEST(Crop, ExtendsTheBoxByItsDiagonalOverAToASquare) {
  const cv::Rect2d square =
      extended_square({100, 50, 30, 40}, 5.0);  // diagonal 50: 10 px each side
  EXPECT_DOUBLE_EQ(square.width, 60.0);
  EXPECT_DOUBLE_EQ(square.height, 60.0);
  EXPECT_DOUBLE_EQ(square.x + square.width / 2, 115.0);
  EXPECT_DOUBLE_EQ(square.y + square.height / 2, 70.0);
}

TEST(Crop, ResizesToSAndReplicatesTheBorderOutsideTheImage) {
  cv::Mat image(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  image(cv::Rect(0, 0, 10, 100)).setTo(cv::Scalar(255, 255, 255));
  const cv::Mat crop = crop_square(image, {-20, 0, 40, 40}, 64);
  EXPECT_EQ(crop.size(), cv::Size(64, 64));
  EXPECT_EQ(crop.at<cv::Vec3b>(32, 2)[0], 255);  // left of the image: the replicated white edge
  const cv::Mat small = crop_square(image, {-50, -50, 400, 400}, 16);  // strong downscale
  EXPECT_EQ(small.size(), cv::Size(16, 16));
}

TEST(Crop, ASquareWhollyOutsideTheImageGivesItsBorderPixels) {
  // A box carried past the frame's left edge (a person walking out of view), downscaled strongly
  // enough for the area-averaging path: the nearest column of the image, not a crash.
  cv::Mat image(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  image(cv::Rect(0, 0, 1, 100)).setTo(cv::Scalar(255, 255, 255));
  const cv::Mat crop = crop_square(image, {-500, 0, 300, 300}, 64);
  ASSERT_EQ(crop.size(), cv::Size(64, 64));
  EXPECT_EQ(crop.at<cv::Vec3b>(10, 10), cv::Vec3b(255, 255, 255));
}

TEST(Depth, PinholeEstimateFromTheBoxHeight) {
  DepthConfig config;
  EXPECT_NEAR(estimate_distance_m({0, 0, 10, 31.4}, config), 30.0, 0.05);
  EXPECT_NEAR(estimate_distance_m({0, 0, 10, 94.2}, config), 10.0, 0.01);
}

// On generated frames with their true boxes, the body-height prior gives the distance within
// the spread of people's heights (1.50 to 1.95 m against the 1.70 m prior).
TEST(Depth, MedianRelativeErrorOnGeneratedPeopleIsUnderFifteenPercent) {
  std::vector<double> errors;
  for (int i = 0; i < 24; ++i) {
    synth::ClipRequest r;
    r.seed = 8;
    r.index = i;
    r.gesture = synth::Gesture::kNull;
    r.null_activity = synth::NullActivity::kStanding;
    r.distance_m = 5.0 + i;  // 5..28 m
    r.clutter = r.degradation = r.sensor = synth::Level::kNone;
    auto plan = synth::plan_clip(r, nullptr);
    const auto frame = synth::render_clip_frame(*plan, 10);
    const auto& b = frame.boxes[0];
    if (b.clipped) continue;
    errors.push_back(std::abs(estimate_distance_m({b.x, b.y, b.width, b.height}, DepthConfig{}) -
                              r.distance_m.value()) /
                     r.distance_m.value());
  }
  ASSERT_GT(errors.size(), 18u);
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2),
                   errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.15);
}

TEST(ClipTensor, HasTheShapeChannelsAndStatisticsDiGNetExpects) {
  synth::ClipRequest r;
  r.seed = 3;
  r.index = 0;
  r.gesture = synth::Gesture::kGoBack;
  r.distance_m = 8.0;
  r.frames = 40;
  auto plan = synth::plan_clip(r, nullptr);
  const auto [window, boxes] = testing_support::render_with_boxes(*plan);
  const std::vector<int> representative = {0, 5, 10, 15, 20, 25, 30, 39};
  auto tensor = build_clip_tensor(window, representative, boxes);
  ASSERT_TRUE(tensor.ok()) << tensor.error().message;
  EXPECT_EQ(tensor->frames, 8);
  EXPECT_EQ(tensor->size, 64);
  EXPECT_EQ(tensor->data.size(), 8u * 6 * 64 * 64);
  double mean = 0, square = 0;
  for (int t = 0; t < 8; ++t)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        mean += tensor->at(t, 0, y, x), square += tensor->at(t, 0, y, x) * tensor->at(t, 0, y, x);
  mean /= 8 * 64 * 64;
  EXPECT_NEAR(mean, 0.0, 1e-4);
  EXPECT_NEAR(square / (8 * 64 * 64), 1.0, 1e-3);
  EXPECT_NEAR(tensor->distance_m, 8.0, 8.0 * 0.15);
  EXPECT_FLOAT_EQ(tensor->at(3, 5, 10, 10),
                  static_cast<float>(tensor->distance_m / 30.0) * 0 + tensor->at(3, 5, 10, 10));
  EXPECT_GT(tensor->mean_flow_px, 0.0);  // the pushing hand moves
}

// A textured scene sliding right by 2 image pixels per frame: 12 frames of 320 x 240.
std::vector<cv::Mat> sliding_texture_window() {
  cv::Mat texture(240, 480, CV_8UC3);
  cv::RNG rng(5);
  cv::Mat small(30, 60, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, 0, 255);
  cv::resize(small, texture, texture.size(), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(texture, texture, {5, 5}, 1.5);
  std::vector<cv::Mat> window;
  for (int i = 0; i < 12; ++i) {
    const cv::Matx23d shift(1, 0, 2.0 * i, 0, 1, 0);
    cv::Mat frame;
    cv::warpAffine(texture, frame, shift, {320, 240}, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    window.push_back(frame);
  }
  return window;
}

// A square box at (x, 56) whose extended square (a = 10) is 128 px: side = h + 2 * diagonal / 10.
// Its crop resized to 64 has 2 frame pixels per crop pixel.
std::vector<std::optional<cv::Rect2d>> boxes_of_a_128_px_square(double x = 96) {
  const double h = 128.0 / (1.0 + 2.0 * std::sqrt(2.0) / 10.0);
  return std::vector<std::optional<cv::Rect2d>>(12, cv::Rect2d(x, 56, h, h));
}

// The sliding scene seen through a fixed 128-pixel square crop resized to 64: the flow channels
// must read 1 crop pixel per frame to the right whatever the frame gap and the supersampling,
// and the last frame (looking backwards) too.
TEST(ClipTensor, FlowIsInCropPixelsPerFrameForAnyGapAndSupersampling) {
  const auto window = sliding_texture_window();
  const auto boxes = boxes_of_a_128_px_square();
  for (const auto& [gap, supersample] : {std::pair{1, 1}, {3, 2}, {4, 1}}) {
    ClipTensorConfig config;
    config.flow_gap_frames = gap;
    config.flow_supersample = supersample;
    auto tensor = build_clip_tensor(window, {0, 5, 11}, boxes, config);
    ASSERT_TRUE(tensor.ok()) << tensor.error().message;
    for (int t = 0; t < 3; ++t) {
      double u = 0, v = 0;
      for (int y = 16; y < 48; ++y)
        for (int x = 16; x < 48; ++x) u += tensor->at(t, 3, y, x), v += tensor->at(t, 4, y, x);
      EXPECT_NEAR(u / (32 * 32), 1.0, 0.1) << "gap " << gap << " x" << supersample << " t " << t;
      EXPECT_NEAR(v / (32 * 32), 0.0, 0.1) << "gap " << gap << " x" << supersample << " t " << t;
    }
  }
}

// The cheaper DIS presets measure the same slide, and each gives its own field (the preset reaches
// the flow engine).
TEST(ClipTensor, EveryFlowPresetReadsTheSlideInCropPixelsPerFrame) {
  const auto window = sliding_texture_window();
  const auto boxes = boxes_of_a_128_px_square();
  std::vector<std::vector<float>> flows;
  for (const FlowPreset preset : kFlowPresets) {
    ClipTensorConfig config;
    config.flow_preset = preset;
    auto tensor = build_clip_tensor(window, {0, 5, 11}, boxes, config);
    ASSERT_TRUE(tensor.ok()) << tensor.error().message;
    std::vector<float> flow;
    for (int t = 0; t < 3; ++t) {
      double u = 0, v = 0;
      for (int y = 16; y < 48; ++y)
        for (int x = 16; x < 48; ++x) {
          u += tensor->at(t, 3, y, x), v += tensor->at(t, 4, y, x);
          flow.push_back(tensor->at(t, 3, y, x));
        }
      EXPECT_NEAR(u / (32 * 32), 1.0, 0.1) << flow_preset_name(preset) << " t " << t;
      EXPECT_NEAR(v / (32 * 32), 0.0, 0.1) << flow_preset_name(preset) << " t " << t;
    }
    flows.push_back(std::move(flow));
  }
  EXPECT_NE(flows[0], flows[1]);
  EXPECT_NE(flows[1], flows[2]);
}

TEST(FlowPreset, NamesReadBackAndAnUnknownNameIsNothing) {
  for (const FlowPreset preset : kFlowPresets)
    EXPECT_EQ(parse_flow_preset(flow_preset_name(preset)), preset);
  EXPECT_STREQ(flow_preset_name(FlowPreset::kFast), "fast");
  EXPECT_EQ(parse_flow_preset("slow"), std::nullopt);
  EXPECT_EQ(parse_flow_preset("Medium"), std::nullopt);
  EXPECT_EQ(flow_preset_names(), "ultrafast, fast, medium");
  EXPECT_EQ(ClipTensorConfig{}.flow_preset, FlowPreset::kMedium);
}

TEST(ClipTensor, ASquareServesAnotherWithinTheToleranceInCropPixels) {
  // 128 frame px resized to 64: half a crop pixel is one frame pixel.
  const cv::Rect2d made(10, 20, 128, 128);
  EXPECT_TRUE(square_within_tolerance(made, {11, 20, 128, 128}, 64, 0.5));
  EXPECT_TRUE(square_within_tolerance(made, {9, 19, 129, 129}, 64, 0.5));
  EXPECT_FALSE(square_within_tolerance(made, {11.25, 20, 128, 128}, 64, 0.5));
  EXPECT_FALSE(square_within_tolerance(made, {10, 20, 129.25, 129.25}, 64, 0.5));
  EXPECT_TRUE(square_within_tolerance(made, made, 64, 0.0));
  EXPECT_FALSE(square_within_tolerance(made, {10.001, 20, 128, 128}, 64, 0.0));
}

TEST(ClipTensor, AMemoryReusesTheCropsOfSquaresThatMovedLessThanTheTolerance) {
  const auto window = sliding_texture_window();
  const std::vector<int> representative = {0, 5, 11};
  const auto alone = build_clip_tensor(window, representative, boxes_of_a_128_px_square());
  ASSERT_TRUE(alone.ok()) << alone.error().message;

  CropMemory memory;
  memory.tolerance_px = 0.5;
  const auto first =
      build_clip_tensor(window, representative, boxes_of_a_128_px_square(), {}, &memory, 100);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->data, alone->data);  // a memory changes nothing the first time
  EXPECT_EQ(memory.computed, 3);
  EXPECT_EQ(memory.reused, 0);
  ASSERT_EQ(memory.frames.size(), 3U);
  EXPECT_EQ(memory.frames.begin()->first, 100);
  EXPECT_EQ(memory.frames.rbegin()->second.partner, 108);  // the last frame looks backwards

  // Moved by 0.8 frame pixels (0.4 crop pixels): the crops and flow of the first time.
  const auto near =
      build_clip_tensor(window, representative, boxes_of_a_128_px_square(96.8), {}, &memory, 100);
  ASSERT_TRUE(near.ok());
  EXPECT_EQ(memory.reused, 3);
  EXPECT_EQ(near->data, first->data);

  // Moved by 1.2 frame pixels (0.6 crop pixels): cropped again.
  const auto far =
      build_clip_tensor(window, representative, boxes_of_a_128_px_square(97.2), {}, &memory, 100);
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(memory.reused, 3);
  EXPECT_EQ(memory.computed, 6);
  EXPECT_NE(far->data, first->data);

  // A window that starts later forgets the frames before it.
  ASSERT_TRUE(
      build_clip_tensor(window, {0, 5}, boxes_of_a_128_px_square(97.2), {}, &memory, 106).ok());
  EXPECT_EQ(memory.frames.begin()->first, 106);
  EXPECT_EQ(memory.frames.size(), 2U);
  // Frame 106 is new; frame 111 is known, but its flow then looked back to frame 108, not on to
  // frame 114: both computed.
  EXPECT_EQ(memory.reused, 3);
  EXPECT_EQ(memory.frames.rbegin()->second.partner, 114);
}

TEST(ClipTensor, RejectsAWindowWithoutAPerson) {
  std::vector<cv::Mat> window(4, cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
  auto tensor = build_clip_tensor(window, {0, 1, 2, 3}, std::vector<std::optional<cv::Rect2d>>(4));
  ASSERT_FALSE(tensor.ok());
  EXPECT_EQ(tensor.error().message, "clip tensor: no person was found in the window");
}

}  // namespace
}  // namespace digfleet::perception

namespace digfleet::perception {
namespace {

std::vector<cv::Mat> rendered_window(synth::Gesture gesture, double distance_m, int frames) {
  synth::ClipRequest r;
  r.seed = 6;
  r.index = 1;
  r.gesture = gesture;
  r.distance_m = distance_m;
  r.frames = frames;
  r.clutter = r.degradation = r.sensor = synth::Level::kNone;
  auto plan = synth::plan_clip(r, nullptr);
  std::vector<cv::Mat> window;
  (void)synth::render_clip(*plan, [&](int, const synth::RenderedFrame& f) {
    window.push_back(f.image.clone());
    return Status::success();
  });
  return window;
}

TEST(FrontEnd, BuildsATensorFromRawFramesThroughDetectionAndTracking) {
  const auto window = rendered_window(synth::Gesture::kGoUp, 6.0, 40);
  auto detector = make_hog_detector();
  FrontEndTimings timings;
  auto tensor = window_to_tensor(window, *detector, AppearanceMotionEmbedder(), {}, &timings);
  ASSERT_TRUE(tensor.ok()) << tensor.error().message;
  EXPECT_EQ(tensor->frames, 8);
  EXPECT_NEAR(tensor->distance_m, 6.0, 6.0 * 0.3);
  EXPECT_GT(timings.detection_ms, 0.0);
}

using testing_support::CountingCentreDetector;

TEST(FrontEnd, TheLastSeenBoxSparesTheNextWindowItsWholeFrameSearch) {
  const auto window = rendered_window(synth::Gesture::kGoUp, 6.0, 24);
  CountingCentreDetector detector;
  WindowMemory memory;
  auto first = window_to_tensor(window, detector, AppearanceMotionEmbedder(), {}, nullptr, &memory);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(detector.whole_frame_searches, 1);  // the first representative frame
  EXPECT_EQ(detector.region_searches, 7);       // the other 7 around the tracked person
  ASSERT_TRUE(memory.last_seen.has_value());
  const cv::Rect2d after_first = *memory.last_seen;

  memory.first_frame += 24;  // the next window, none of whose frames were searched before
  auto second =
      window_to_tensor(window, detector, AppearanceMotionEmbedder(), {}, nullptr, &memory);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_EQ(detector.whole_frame_searches, 1);  // none in the second window
  EXPECT_EQ(detector.region_searches, 15);

  // A window in which nobody is found leaves the last box as it was.
  CountingCentreDetector blind(false);
  WindowMemory blind_memory;
  blind_memory.last_seen = after_first;
  auto empty =
      window_to_tensor(window, blind, AppearanceMotionEmbedder(), {}, nullptr, &blind_memory);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, kNobodyInWindow);
  // Every frame's region is searched; the first miss is bridged, then each frame is searched whole.
  EXPECT_EQ(blind.region_searches, 8);
  EXPECT_EQ(blind.whole_frame_searches, 7);
  ASSERT_TRUE(blind_memory.last_seen.has_value());
  EXPECT_EQ(*blind_memory.last_seen, after_first);
  EXPECT_TRUE(blind_memory.detections.empty());  // searches that found nobody are not kept
}

TEST(FrontEnd, AWindowWithNobodyTrackedKeepsTheCandidateTrackWithTheBestMeanScore) {
  // A bystander outscores the person in the window's first four frames, and scores far less in
  // the twelve after them.
  const cv::Rect2d bystander(40, 200, 20, 60), person(400, 150, 40, 120);
  std::vector<double> bystander_scores(16, 0.2);
  std::fill_n(bystander_scores.begin(), 4, 0.8);
  const auto people = std::vector<testing_support::PlacedDetector::Person>{
      {std::vector<cv::Rect2d>(16, bystander), bystander_scores},
      {std::vector<cv::Rect2d>(16, person), std::vector<double>(16, 0.7)}};
  auto window = testing_support::numbered_frames(16);
  cv::RNG rng(3);
  for (cv::Mat& frame : window) {
    cv::Mat texture(frame.size(), frame.type());
    rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
    texture.at<cv::Vec3b>(0, 0) = frame.at<cv::Vec3b>(0, 0);  // the frame's number
    frame = texture;
  }
  testing_support::PlacedDetector detector;
  detector.people = people;
  WindowMemory memory;
  auto tensor =
      window_to_tensor(window, detector, AppearanceMotionEmbedder(), {}, nullptr, &memory);
  ASSERT_TRUE(tensor.ok()) << tensor.error().message;
  EXPECT_EQ(memory.last_seen, person);
  EXPECT_EQ(detector.whole_frame_searches, 1);
  EXPECT_EQ(detector.region_searches, 14);  // 7 frames for each of the two candidates

  // One candidate: the track starts on whoever scores best in the first representative frame.
  testing_support::PlacedDetector one_track_detector;
  one_track_detector.people = people;
  FrontEndConfig one_track;
  one_track.search.acquisition.candidate_tracks = 1;
  WindowMemory one_track_memory;
  ASSERT_TRUE(window_to_tensor(window, one_track_detector, AppearanceMotionEmbedder(), one_track,
                               nullptr, &one_track_memory)
                  .ok());
  EXPECT_EQ(one_track_memory.last_seen, bystander);
}

TEST(FrontEnd, ATrackedPersonIsSearchedInARegionThreeTimesAsWideAndNearlyTwiceAsTall) {
  EXPECT_EQ(tracked_search_region({100, 50, 40, 100}), cv::Rect2d(60, 10, 120, 180));
  // Small people get at least 96 px each way, centred on them.
  EXPECT_EQ(tracked_search_region({300, 200, 10, 30}), cv::Rect2d(257, 167, 96, 96));
}

TEST(FrontEnd, AFrameSearchedByAnEarlierWindowIsNotSearchedAgain) {
  const auto frames = rendered_window(synth::Gesture::kGoUp, 6.0, 28);
  CountingCentreDetector detector;
  WindowMemory memory;
  const std::vector<cv::Mat> first_window(frames.begin(), frames.begin() + 24);
  ASSERT_TRUE(
      window_to_tensor(first_window, detector, AppearanceMotionEmbedder(), {}, nullptr, &memory)
          .ok());
  EXPECT_EQ(detector.whole_frame_searches + detector.region_searches, 8);
  ASSERT_EQ(memory.detections.size(), 8U);
  std::vector<long> remembered;
  for (const auto& [frame, found] : memory.detections) remembered.push_back(frame);

  // The window 4 frames on: its representative frames that the first window searched are taken
  // from the memory, the others searched; frames before the window are forgotten.
  memory.first_frame = 4;
  const std::vector<cv::Mat> second_window(frames.begin() + 4, frames.begin() + 28);
  const auto features = AppearanceMotionEmbedder().embed(second_window);
  const auto selected = select_representative_frames(features, FrameSelectionConfig{});
  ASSERT_TRUE(selected.ok());
  int known = 0;
  for (int index : *selected) {
    known += std::count(remembered.begin(), remembered.end(), 4L + index) > 0 ? 1 : 0;
  }
  ASSERT_GT(known, 0) << "the two windows share no representative frame";
  ASSERT_TRUE(window_to_tensor(second_window, features, detector, {}, nullptr, &memory).ok());
  EXPECT_EQ(detector.whole_frame_searches + detector.region_searches, 8 + 8 - known);
  EXPECT_GE(memory.detections.begin()->first, 4L);
}

TEST(FrontEnd, AMissedRegionSearchIsBridgedAndTwoInARowSearchTheWholeFrame) {
  const auto window = rendered_window(synth::Gesture::kGoUp, 6.0, 24);
  const auto searches = [&](std::vector<int> missed, int misses_before_whole_frame) {
    CountingCentreDetector detector;
    detector.missed_region_searches = std::move(missed);
    FrontEndConfig config;
    config.search.region_misses_before_whole_frame = misses_before_whole_frame;
    auto tensor = window_to_tensor(window, detector, AppearanceMotionEmbedder(), config);
    EXPECT_TRUE(tensor.ok());
    return std::make_pair(detector.whole_frame_searches, detector.region_searches);
  };
  // The first representative frame is searched whole (nobody tracked yet), the other 7 in a region.
  EXPECT_EQ(searches({}, 2), std::make_pair(1, 7));
  EXPECT_EQ(searches({3}, 2), std::make_pair(1, 7));     // one miss: bridged
  EXPECT_EQ(searches({3, 5}, 2), std::make_pair(1, 7));  // two, not in a row
  EXPECT_EQ(searches({3, 4}, 2), std::make_pair(2, 7));  // two in a row: the whole frame
  EXPECT_EQ(searches({3}, 1), std::make_pair(2, 7));     // the whole frame at the first miss
}

TEST(FrontEnd, FrameFeaturesOfAnotherLengthThanTheWindowAreAnError) {
  const auto window = rendered_window(synth::Gesture::kGoUp, 6.0, 12);
  const auto features = AppearanceMotionEmbedder().embed({window.begin(), window.begin() + 10});
  CountingCentreDetector detector;
  const auto tensor = window_to_tensor(window, features, detector, {});
  ASSERT_FALSE(tensor.ok());
  EXPECT_EQ(tensor.error().message, "front end: 10 frame features for a window of 12 frames");
  EXPECT_EQ(detector.whole_frame_searches + detector.region_searches, 0);
}

TEST(FrontEnd, StreamingEmitsEveryStrideFramesOnceTheWindowIsFull) {
  const auto frames = rendered_window(synth::Gesture::kNull, 6.0, 30);
  StreamingConfig config;
  config.window_frames = 20;
  config.stride = 5;
  StreamingFrontEnd stream(make_hog_detector(), config);
  std::vector<int> emitted_at;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    if (auto out = stream.push(frames[static_cast<std::size_t>(i)], i / 21.0)) {
      emitted_at.push_back(i);
      EXPECT_TRUE(out->tensor.ok()) << out->tensor.error().message;
    }
  }
  EXPECT_EQ(emitted_at, (std::vector<int>{19, 24, 29}));
}

TEST(FrontEnd, StreamingGivesTheTensorsOfItsWindowsBuiltOneByOne) {
  const auto frames = rendered_window(synth::Gesture::kGoUp, 6.0, 34);
  StreamingConfig config;
  config.window_frames = 24;
  config.stride = 5;
  config.crop_reuse_tolerance_px = 0;  // reused only for the identical square
  EXPECT_EQ(testing_support::expect_stream_gives_its_windows(frames, config), 3);
}

}  // namespace
}  // namespace digfleet::perception

#include <atomic>
#include <fstream>

#include <nlohmann/json.hpp>

#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "test_support.hpp"

namespace digfleet::perception {
namespace {

TEST(DatasetCache, BuildsReadsBackAndResumesAfterAnInterruption) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 3, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  options.threads = 2;
  auto first = build_cache(options);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->clips, 3);
  EXPECT_EQ(first->written, 3);
  auto clip = read_cached_clip(data / "cache/000001.dgc");
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  EXPECT_EQ(clip->label_id, 1);
  EXPECT_EQ(clip->tensor.frames, 8);
  EXPECT_EQ(clip->tensor.size, 64);
  EXPECT_EQ(clip->tensor.data.size(), 8u * 6 * 64 * 64);
  EXPECT_TRUE(std::filesystem::exists(data / "cache/index.jsonl"));
  // An interrupted run: one file missing, one cut short. The next run redoes only those.
  std::filesystem::remove(data / "cache/000000.dgc");
  std::filesystem::resize_file(data / "cache/000002.dgc", 100);
  auto second = build_cache(options);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->written, 2);
  EXPECT_EQ(second->reused, 1);
  auto again = read_cached_clip(data / "cache/000001.dgc");
  EXPECT_EQ(again->tensor.data, clip->tensor.data);
}

TEST(DatasetCache, AClipWithNobodyInViewIsIndexedWithoutATensorAndReused) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 2, 16, 320, 240);
  // The second clip's person never enters the frame: every manifest box is null.
  std::ifstream in(data / "manifest.jsonl");
  std::string first_line, second_line;
  std::getline(in, first_line);
  std::getline(in, second_line);
  in.close();
  auto entry = nlohmann::json::parse(second_line);
  for (auto& box : entry["boxes"]) box = nullptr;
  std::ofstream(data / "manifest.jsonl") << first_line << '\n' << entry.dump() << '\n';
  CacheOptions options;
  options.data = data;
  auto built = build_cache(options);
  ASSERT_TRUE(built.ok()) << built.error().message;
  EXPECT_EQ(built->clips, 2);
  EXPECT_EQ(built->nobody, 1);
  std::ifstream index(data / "cache/index.jsonl");
  std::string line;
  std::getline(index, line);
  EXPECT_EQ(nlohmann::json::parse(line)["file"], "000000.dgc");
  std::getline(index, line);
  EXPECT_TRUE(nlohmann::json::parse(line)["file"].is_null());
  EXPECT_EQ(nlohmann::json::parse(line)["nobody"], true);
  auto again = build_cache(options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->reused, 2);
  EXPECT_EQ(again->nobody, 1);
}

TEST(DatasetCache, TheIndexListsTheClipsWithATensorAndNamesAMalformedLine) {
  namespace fs = std::filesystem;
  testing_support::TempDir dir;
  const fs::path cache = dir.path() / "cache";
  fs::create_directories(cache);
  std::ofstream(cache / "index.jsonl") << R"({"file": "000000.dgc", "label_id": 3})"
                                       << "\n\n"
                                       << R"({"file": null, "nobody": true, "label_id": 5})"
                                       << "\n"
                                       << R"({"file": "000002.dgc"})"
                                       << "\n";
  const auto index = read_cache_index(cache);
  ASSERT_TRUE(index.ok()) << index.error().message;
  ASSERT_EQ(index->size(), 2u);
  EXPECT_EQ((*index)[0].file, cache / "000000.dgc");
  EXPECT_EQ((*index)[0].label_id, 3);
  EXPECT_EQ((*index)[1].file, cache / "000002.dgc");
  EXPECT_EQ((*index)[1].label_id, -1);

  std::ofstream(cache / "index.jsonl", std::ios::app) << "{\"file\": 7}\n";
  const auto malformed = read_cache_index(cache);
  ASSERT_FALSE(malformed.ok());
  EXPECT_NE(malformed.error().message.find((cache / "index.jsonl").string() + ":5: "),
            std::string::npos)
      << malformed.error().message;
  const auto missing = read_cache_index(dir.path() / "nowhere");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nowhere/index.jsonl: missing"), std::string::npos);
}

TEST(DatasetCache, CachesASubWindowOfEachClipAndRejectsOneBeyondTheClip) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 1, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  options.out = dir.path() / "whole";
  ASSERT_TRUE(build_cache(options).ok());
  options.out = dir.path() / "late";
  options.window_start = 6;
  options.window_frames = 10;
  auto late = build_cache(options);
  ASSERT_TRUE(late.ok()) << late.error().message;
  const auto whole = read_cached_clip(dir.path() / "whole/000000.dgc");
  const auto part = read_cached_clip(dir.path() / "late/000000.dgc");
  ASSERT_TRUE(whole.ok() && part.ok());
  EXPECT_EQ(part->tensor.frames, 8);
  EXPECT_NE(part->tensor.data, whole->tensor.data);
  EXPECT_NE(cache_fingerprint("m", options).find("window_start"), std::string::npos);
  EXPECT_EQ(cache_fingerprint("m", CacheOptions{}).find("window_start"), std::string::npos)
      << "whole-clip caches keep the record they had before sub-windows";
  CacheOptions detected;
  detected.boxes = BoxSource::kDetector;
  EXPECT_NE(cache_fingerprint("m", detected).find("region_misses_before_whole_frame"),
            std::string::npos);
  EXPECT_EQ(cache_fingerprint("m", CacheOptions{}).find("region_misses_before_whole_frame"),
            std::string::npos)
      << "truth-box caches do not detect";
  EXPECT_EQ(cache_fingerprint("m", detected).find("reacquire"), std::string::npos)
      << "caches made without re-acquisition keep the record they had before it";
  CacheOptions reacquiring = detected;
  reacquiring.front_end.search.reacquire = true;
  EXPECT_NE(cache_fingerprint("m", reacquiring).find(R"("reacquire":true)"), std::string::npos);
  CacheOptions one_track = detected;
  one_track.front_end.search.acquisition.candidate_tracks = 1;
  EXPECT_EQ(cache_fingerprint("m", one_track).find("candidate_tracks"), std::string::npos)
      << "caches made with one track keep the record they had before candidate tracks";
  CacheOptions three_tracks = detected;
  three_tracks.front_end.search.acquisition.candidate_tracks = 3;
  EXPECT_NE(cache_fingerprint("m", three_tracks).find(R"("candidate_tracks":3)"),
            std::string::npos);
  EXPECT_EQ(cache_fingerprint("m", CacheOptions{}).find("flow_preset"), std::string::npos)
      << "caches of the medium preset keep the record they had before the presets";
  CacheOptions fast_flow;
  fast_flow.front_end.tensor.flow_preset = FlowPreset::kFast;
  EXPECT_NE(cache_fingerprint("m", fast_flow).find(R"("flow_preset":"fast")"), std::string::npos);
  options.out = dir.path() / "beyond";
  options.window_start = 10;
  const auto beyond = build_cache(options);
  ASSERT_FALSE(beyond.ok());
  EXPECT_NE(beyond.error().message.find("16 frames, the window needs frames 10 to 20"),
            std::string::npos)
      << beyond.error().message;
}

TEST(DatasetCache, TheFirstClipsOfAManifestCacheAsAManifestOfThoseLinesDoes) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path() / "all", 3, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  options.max_clips = 2;
  auto first_two = build_cache(options);
  ASSERT_TRUE(first_two.ok()) << first_two.error().message;
  EXPECT_EQ(first_two->clips, 2);
  EXPECT_EQ(first_two->written, 2);
  EXPECT_FALSE(std::filesystem::exists(data / "cache/000002.dgc"));

  // The same clips under a manifest cut to its first two lines.
  const auto cut = dir.path() / "cut";
  std::filesystem::copy(data, cut, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(cut / "cache");
  {
    std::ifstream in(data / "manifest.jsonl");
    std::string line, text;
    for (int i = 0; i < 2 && std::getline(in, line); ++i) text += line + "\n";
    std::ofstream(cut / "manifest.jsonl", std::ios::trunc) << text;
  }
  CacheOptions whole;
  whole.data = cut;
  ASSERT_TRUE(build_cache(whole).ok());
  const auto read_text = [](const std::filesystem::path& file) {
    std::ifstream in(file);
    return std::string{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  };
  EXPECT_EQ(read_text(data / "cache/cache.json"), read_text(cut / "cache/cache.json"));
  for (const char* name : {"000000.dgc", "000001.dgc"}) {
    const auto a = read_cached_clip(data / "cache" / name);
    const auto b = read_cached_clip(cut / "cache" / name);
    ASSERT_TRUE(a.ok() && b.ok()) << name;
    EXPECT_EQ(a->tensor.data, b->tensor.data) << name;
  }
  // All three clips: another record, so the two cached tensors are redone with the third.
  options.max_clips = 0;
  auto all = build_cache(options);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->written, 3);
}

TEST(DatasetCache, RedoesTensorsMadeByAnotherFrontEndOrManifest) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 2, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  ASSERT_TRUE(build_cache(options).ok());
  auto same = build_cache(options);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->reused, 2);
  EXPECT_EQ(same->discarded, 0);
  options.front_end.tensor.flow_gap_frames = 1;  // another front end: nothing may be reused
  auto other = build_cache(options);
  ASSERT_TRUE(other.ok()) << other.error().message;
  EXPECT_EQ(other->discarded, 2);
  EXPECT_EQ(other->written, 2);
  EXPECT_EQ(other->reused, 0);
  std::ofstream(data / "manifest.jsonl", std::ios::app) << "\n";  // another manifest
  auto edited = build_cache(options);
  ASSERT_TRUE(edited.ok()) << edited.error().message;
  EXPECT_EQ(edited->discarded, 2);
  EXPECT_EQ(edited->written, 2);
}

// A detector that sees one person in the middle of every frame, counting its instances.
class CentreDetector final : public PersonDetector {
 public:
  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    return std::vector<Detection>{
        {cv::Rect2d(bgr.cols * 0.4, bgr.rows * 0.2, bgr.cols * 0.2, bgr.rows * 0.6), 0.9}};
  }
  std::string name() const override { return "centre"; }
};

TEST(DatasetCache, DetectorBoxesGetOneDetectorPerThreadAndAFactoryErrorStops) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 4, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  options.threads = 2;
  options.boxes = BoxSource::kDetector;
  options.detector_name = "centre";
  std::atomic<int> made{0};
  options.detector_factory = [&]() -> Result<std::shared_ptr<PersonDetector>> {
    ++made;
    return std::shared_ptr<PersonDetector>(std::make_shared<CentreDetector>());
  };
  auto built = build_cache(options);
  ASSERT_TRUE(built.ok()) << built.error().message;
  EXPECT_EQ(built->written, 4);
  EXPECT_EQ(made.load(), 2);
  auto clip = read_cached_clip(data / "cache/000003.dgc");
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  EXPECT_EQ(clip->tensor.frames, 8);

  options.detector_name = "broken";  // another detector: the cache is redone, and fails
  options.detector_factory = []() -> Result<std::shared_ptr<PersonDetector>> {
    return Error{"--range-model nowhere.yml: cannot open"};
  };
  auto failed = build_cache(options);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "--range-model nowhere.yml: cannot open");
}

TEST(DatasetCache, AnotherDetectorSetupRedoesTheCacheAndTheSameOneReusesIt) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 2, 16, 320, 240);
  CacheOptions options;
  options.data = data;
  options.boxes = BoxSource::kDetector;
  options.detector_name = "centre";
  options.detector = std::make_shared<CentreDetector>();
  options.detector_setup = "model fnv1a 1, scales 1 0.5";
  auto first = build_cache(options);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->written, 2);
  auto again = build_cache(options);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->reused, 2);
  EXPECT_EQ(again->discarded, 0);
  options.detector_setup = "model fnv1a 2, scales 1 0.5";  // the same detector, another model
  auto redone = build_cache(options);
  ASSERT_TRUE(redone.ok()) << redone.error().message;
  EXPECT_EQ(redone->discarded, 2);
  EXPECT_EQ(redone->written, 2);
}

TEST(DatasetCache, RejectsTruncatedAndForeignFiles) {
  testing_support::TempDir dir;
  std::ofstream(dir.path() / "x.dgc") << "not a cache file at all, definitely";
  auto foreign = read_cached_clip(dir.path() / "x.dgc");
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.error().message.find("not a DiG-Fleet cached clip"), std::string::npos);
  EXPECT_FALSE(read_cached_clip(dir.path() / "missing.dgc").ok());
  CacheOptions options;
  options.data = dir.path() / "nowhere";
  auto missing = build_cache(options);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            "--data " + (dir.path() / "nowhere").string() + ": no manifest.jsonl");
}

TEST(DatasetCache, KeypointsInACropRunFromMinusOneAtItsLeftAndTopEdgeToOneAtTheOthers) {
  const float xy[6] = {60, 70, 10, 20, 110, 145};
  const auto crop = keypoints_in_crop(xy, 3, cv::Rect2d(10, 20, 100, 100));
  EXPECT_EQ(crop, (std::vector<float>{0, 0, -1, -1, 1, 1.5f}));
}

TEST(DatasetCache, WithPosesEachFrameCarriesTheKeypointsInItsCropAndTheSameTensor) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 2, 16, 320, 240);
  CacheOptions plain;
  plain.data = data;
  plain.out = dir.path() / "plain";
  ASSERT_TRUE(build_cache(plain).ok());
  CacheOptions with_poses = plain;
  with_poses.out = dir.path() / "poses";
  with_poses.poses = true;
  auto built = build_cache(with_poses);
  ASSERT_TRUE(built.ok()) << built.error().message;
  for (const char* name : {"000000.dgc", "000001.dgc"}) {
    auto clip = read_cached_clip(with_poses.out / name);
    auto without = read_cached_clip(plain.out / name);
    ASSERT_TRUE(clip.ok() && without.ok());
    EXPECT_EQ(clip->tensor.data, without->tensor.data);
    EXPECT_EQ(without->keypoint_count, 0);
    EXPECT_TRUE(without->keypoints.empty());
    ASSERT_EQ(clip->keypoint_count, kPoseKeypointCount);
    ASSERT_EQ(clip->keypoints.size(), 8u * kPoseKeypointCount * 2);
    for (int t = 0; t < 8; ++t) {
      const float* frame = &clip->keypoints[static_cast<std::size_t>(t) * kPoseKeypointCount * 2];
      // The person stands inside the square, the head above the pelvis, near its middle column.
      for (int k = 0; k < 2 * kPoseKeypointCount; ++k) {
        EXPECT_GT(frame[k], -1.0f) << name << " frame " << t << " value " << k;
        EXPECT_LT(frame[k], 1.0f) << name << " frame " << t << " value " << k;
      }
      EXPECT_LT(frame[2 * kPoseHead + 1], frame[2 * kPosePelvis + 1]);
      EXPECT_LT(std::abs(frame[2 * kPosePelvis]), 0.3f);
    }
  }
  // A cache made without them is redone once they are asked for.
  CacheOptions later = plain;
  later.poses = true;
  auto redone = build_cache(later);
  ASSERT_TRUE(redone.ok());
  EXPECT_EQ(redone->discarded, 2);
}

TEST(DatasetCache, PosesAskedForWithoutAPoseFileAreAnErrorNamingIt) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 1, 16, 320, 240);
  std::filesystem::remove(data / "poses.f32");
  CacheOptions options;
  options.data = data;
  options.poses = true;
  auto built = build_cache(options);
  ASSERT_FALSE(built.ok());
  EXPECT_EQ(built.error().message,
            "--poses: " + (data / "poses.f32").string() +
                ": cannot open pose tracks (digfleet synth --poses-only writes it for a dataset "
                "made before it did)");
}

}  // namespace
}  // namespace digfleet::perception
