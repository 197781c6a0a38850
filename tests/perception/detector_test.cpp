#include "digfleet/perception/person_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>

#include "digfleet/perception/person_search.hpp"
#include "digfleet/perception/tracker.hpp"
#include "digfleet/perception/video_source.hpp"
#include "digfleet/synth/clip.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
const fs::path kYolo = fs::path(DIGFLEET_SHARED_DIR) / "models/yolo-fastest-1.1_body";

std::unique_ptr<PersonDetector> make_yolo() {
  DnnDetectorOptions options;
  options.model = kYolo / "yolo-fastest-1.1_body.weights";
  options.config = kYolo / "yolo-fastest-1.1_body.cfg";
  auto detector = make_dnn_detector(options);
  if (!detector) throw std::runtime_error(detector.error().message);
  return std::move(detector).value();
}

// A clean generated frame of a person at a distance, with its ground-truth box.
synth::RenderedFrame person_at(double distance_m, int index) {
  synth::ClipRequest r;
  r.seed = 21;
  r.index = index;
  r.gesture = synth::Gesture::kStop;
  r.distance_m = distance_m;
  r.environment = synth::Environment::kParkingLot;
  r.lighting = synth::Lighting::kOvercast;
  r.clutter = r.degradation = r.sensor = synth::Level::kNone;
  auto plan = synth::plan_clip(r, nullptr);
  return synth::render_clip_frame(*plan, 40);
}

struct Backend {
  const char* name;
  std::function<std::unique_ptr<PersonDetector>()> make;
};
void PrintTo(const Backend& b, std::ostream* os) {
  *os << b.name;
}

class DetectorContract : public ::testing::TestWithParam<Backend> {};

TEST_P(DetectorContract, FindsANearPersonWithSaneSortedDeterministicOutput) {
  auto detector = GetParam().make();
  int found = 0;
  for (int k = 0; k < 4; ++k) {
    const auto frame = person_at(5.0 + k, k);
    auto a = detector->detect(frame.image);
    auto b = detector->detect(frame.image);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_EQ(a->size(), b->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      EXPECT_EQ((*a)[i].box, (*b)[i].box);  // deterministic
      EXPECT_GE((*a)[i].score, 0.0);
      EXPECT_LE((*a)[i].score, 1.0);
      if (i > 0) {
        EXPECT_GE((*a)[i - 1].score, (*a)[i].score);  // best first
      }
      EXPECT_GE((*a)[i].box.x, 0.0);
      EXPECT_LE((*a)[i].box.x + (*a)[i].box.width, frame.image.cols + 1e-9);
    }
    const cv::Rect2d truth(frame.boxes[0].x, frame.boxes[0].y, frame.boxes[0].width,
                           frame.boxes[0].height);
    for (const auto& d : *a) {
      if (iou(d.box, truth) >= 0.5) {
        ++found;
        break;
      }
    }
  }
  // The bar is low on purpose: the real yolo-fastest sees the rendered people only about half the
  // time (a domain gap the synthetic-trained hyper-range detector closes); HOG finds all four.
  EXPECT_GE(found, 2) << GetParam().name << " found the person at 5-8 m in " << found
                      << " of 4 frames";
}

// Where the whole-frame search finds the person, a search of the region around it finds them too,
// answering in frame coordinates.
TEST_P(DetectorContract, SearchesARegionAndAnswersInFrameCoordinates) {
  auto detector = GetParam().make();
  int checked = 0;
  for (int k = 0; k < 4; ++k) {
    const auto frame = person_at(5.0 + k, k);
    const cv::Rect2d truth(frame.boxes[0].x, frame.boxes[0].y, frame.boxes[0].width,
                           frame.boxes[0].height);
    auto full = detector->detect(frame.image);
    ASSERT_TRUE(full.ok());
    const bool found = std::any_of(full->begin(), full->end(),
                                   [&](const Detection& d) { return iou(d.box, truth) >= 0.5; });
    if (!found) continue;
    const cv::Rect2d region(truth.x - truth.width, truth.y - 0.4 * truth.height, 3 * truth.width,
                            1.8 * truth.height);
    auto inside = detector->detect_in(frame.image, region);
    ASSERT_TRUE(inside.ok()) << inside.error().message;
    double best = 0;
    for (const auto& d : *inside) {
      best = std::max(best, iou(d.box, truth));
      EXPECT_GE(d.box.x, region.x - 1e-9);
    }
    EXPECT_GE(best, 0.3) << GetParam().name << " frame " << k;
    ++checked;
  }
  EXPECT_GE(checked, 1);
  auto tiny = detector->detect_in(person_at(6.0, 1).image, {0, 0, 4, 4});  // too small to search
  ASSERT_TRUE(tiny.ok());
  EXPECT_TRUE(tiny->empty());
}

TEST_P(DetectorContract, RejectsAnEmptyFrame) {
  auto detector = GetParam().make();
  EXPECT_FALSE(detector->detect(cv::Mat()).ok());
  EXPECT_FALSE(detector->detect(cv::Mat(10, 10, CV_8UC1)).ok());
}

// Regions smaller than a detector's window (a tracker's region at a frame's edge, a 2 m person
// clipped by the frame) answer "nobody", they do not crash the scan.
TEST_P(DetectorContract, AnswersNobodyInImagesSmallerThanItsWindow) {
  auto detector = GetParam().make();
  cv::Mat noise(40, 9, CV_8UC3);  // a thin strip: scanned (or not) but never a crash
  cv::randu(noise, 0, 255);
  ASSERT_TRUE(detector->detect(noise).ok());
  for (const cv::Mat& image : {cv::Mat(cv::Mat(9, 40, CV_8UC3, cv::Scalar(90, 120, 60))),
                               cv::Mat(cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)))}) {
    auto found = detector->detect(image);
    ASSERT_TRUE(found.ok()) << found.error().message;
    EXPECT_TRUE(found->empty());
  }
  cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(90, 120, 60));
  auto in_region = detector->detect_in(frame, {310, 100, 12, 60});  // 10 px left in the frame
  ASSERT_TRUE(in_region.ok()) << in_region.error().message;
  EXPECT_TRUE(in_region->empty());
}

INSTANTIATE_TEST_SUITE_P(Backends, DetectorContract,
                         ::testing::Values(Backend{"hog", [] { return make_hog_detector(); }},
                                           Backend{"darknet", [] { return make_yolo(); }}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(DarknetDetector, FindsThePersonInTheRealClips) {
  auto detector = make_yolo();
  for (const char* name : {"asl-want.mkv", "asl-again.mkv"}) {
    auto source = open_video_file(fs::path(DIGFLEET_SHARED_DIR) / "data/video" / name);
    ASSERT_TRUE(source.ok());
    auto frames = read_all(**source).value();
    const cv::Mat& middle = frames[frames.size() / 2].image;
    auto detections = detector->detect(middle);
    ASSERT_TRUE(detections.ok());
    ASSERT_FALSE(detections->empty()) << name;
    // A close-range signer: a large box, in the image.
    EXPECT_GT(detections->front().box.height, 0.4 * middle.rows) << name;
    EXPECT_GT(detections->front().score, 0.5) << name;
  }
}

TEST(DarknetDetector, ReportsMissingFiles) {
  DnnDetectorOptions options;
  options.model = "/nonexistent/x.weights";
  auto missing = make_dnn_detector(options);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/x.weights: detector model file not found");
  options.model = kYolo / "yolo-fastest-1.1_body.weights";
  options.config = "/nonexistent/x.cfg";
  missing = make_dnn_detector(options);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/x.cfg: Darknet .cfg file not found");
}

TEST(NonMaximumSuppression, KeepsTheBestOfOverlappingBoxes) {
  const auto kept = non_maximum_suppression(
      {{{0, 0, 10, 20}, 0.5}, {{1, 1, 10, 20}, 0.9}, {{50, 0, 10, 20}, 0.4}}, 0.45);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].score, 0.9);
  EXPECT_EQ(kept[1].box.x, 50);
  EXPECT_NEAR(iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0, 1e-12);
}

TEST(NonMaximumFusion, KeepsWhatSuppressionKeepsWithScoreWeightedBoxes) {
  // The best box (0.75) and one overlapping it at IoU 2/3 (0.25) fuse: each corner is
  // 0.75 a + 0.25 b. The third overlaps the best at IoU 0.6, under the fusion's 0.65: suppressed,
  // not fused. The fourth overlaps nothing and keeps its box.
  const std::vector<Detection> detections = {{{2, 0, 10, 20}, 0.25},
                                             {{0, 0, 10, 20}, 0.75},
                                             {{0, 5, 10, 20}, 0.5},
                                             {{50, 0, 10, 20}, 0.4}};
  const auto fused = non_maximum_fusion(detections, 0.3, 0.65);
  const auto plain = non_maximum_suppression(detections, 0.3);
  ASSERT_EQ(fused.size(), 2u);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(fused[0].score, 0.75);
  EXPECT_EQ(fused[0].box, cv::Rect2d(0.5, 0, 10, 20));
  EXPECT_EQ(plain[0].box, cv::Rect2d(0, 0, 10, 20));
  EXPECT_EQ(fused[1].score, 0.4);
  EXPECT_EQ(fused[1].box, cv::Rect2d(50, 0, 10, 20));
}

TEST(NonMaximumFusion, WithNothingCloseEnoughIsSuppression) {
  const std::vector<Detection> detections = {
      {{0, 0, 10, 20}, 0.5}, {{1, 1, 10, 20}, 0.9}, {{50, 0, 10, 20}, 0.4}};
  const auto fused = non_maximum_fusion(detections, 0.45, 1.0);
  const auto plain = non_maximum_suppression(detections, 0.45);
  ASSERT_EQ(fused.size(), plain.size());
  for (std::size_t i = 0; i < fused.size(); ++i) {
    EXPECT_EQ(fused[i].box, plain[i].box);
    EXPECT_EQ(fused[i].score, plain[i].score);
  }
}

TEST(Tracker, BridgesMissedFramesThenLosesTheTrack) {
  TrackerConfig config;
  config.max_missed_frames = 2;
  std::vector<std::vector<Detection>> frames = {
      {{{100, 100, 20, 50}, 0.9}}, {{{102, 100, 20, 50}, 0.9}}, {}, {}, {},
      {{{300, 50, 20, 50}, 0.9}}};
  const auto boxes = track_boxes(frames, config);
  ASSERT_TRUE(boxes[2].has_value());  // bridged
  ASSERT_TRUE(boxes[3].has_value());
  EXPECT_FALSE(boxes[4].has_value());  // lost after 2 misses
  ASSERT_TRUE(boxes[5].has_value());   // a new track starts
  EXPECT_EQ(boxes[5]->x, 300);
}

TEST(SteadyBoxes, PutsJitteredCentresOnTheirLineAndSizesAtTheMedian) {
  // A person walking 2 px per frame to the right; the detector's boxes jitter around the path.
  std::vector<std::optional<cv::Rect2d>> boxes(7);
  const double jitter_x[] = {1, -1, 0, 0, 2, -2, 0}, heights[] = {50, 54, 0, 48, 52, 50, 0};
  for (int i : {0, 1, 3, 4, 5}) {
    const double h = heights[i], w = h / 2;
    boxes[i] = cv::Rect2d(100 + 2 * i + jitter_x[i] - w / 2, 200 - h / 2, w, h);
  }
  const auto steady = steady_boxes(boxes);
  ASSERT_EQ(steady.size(), boxes.size());
  EXPECT_FALSE(steady[2].has_value());  // no box stays no box
  EXPECT_FALSE(steady[6].has_value());
  // The least-squares line through the jittered centres (x = 101, 101, 106, 110, 108 at frames
  // 0, 1, 3, 4, 5), by its textbook formula.
  const std::vector<double> t = {0, 1, 3, 4, 5};
  const std::vector<double> x = {101, 101, 106, 110, 108};
  const double mt = 2.6, mx = 105.2;
  double stt = 0, stx = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    stt += (t[k] - mt) * (t[k] - mt), stx += (t[k] - mt) * (x[k] - mx);
  for (int i : {0, 1, 3, 4, 5}) {
    ASSERT_TRUE(steady[i].has_value());
    EXPECT_DOUBLE_EQ(steady[i]->height, 50.0);  // median of 50, 54, 48, 52, 50
    EXPECT_DOUBLE_EQ(steady[i]->width, 25.0);
    EXPECT_NEAR(steady[i]->x + steady[i]->width / 2, mx + stx / stt * (i - mt), 1e-9);
    EXPECT_NEAR(steady[i]->y + steady[i]->height / 2, 200.0, 1e-9);
  }
}

TEST(SteadyBoxes, LeavesFewerThanTwoBoxesAsTheyAre) {
  std::vector<std::optional<cv::Rect2d>> one(3);
  one[1] = cv::Rect2d(1, 2, 3, 4);
  EXPECT_EQ(steady_boxes(one), one);
  EXPECT_TRUE(steady_boxes({}).empty());
}

TEST(Tracker, ReacquiringRestartsOnTheBestDetectionWhenNoneAssociates) {
  PersonTracker tracker;
  (void)tracker.update({{{100, 100, 20, 50}, 0.8}});
  (void)tracker.update({{{110, 100, 20, 50}, 0.8}});  // moving right: a velocity of 5 px
  const auto box = tracker.reacquire({{{400, 80, 24, 60}, 0.7}, {{300, 80, 24, 60}, 0.6}});
  ASSERT_TRUE(box.has_value());
  EXPECT_EQ(*box, cv::Rect2d(400, 80, 24, 60));
  // The new track starts still: with nothing found next, it stays where it was found.
  const auto bridged = tracker.update({});
  ASSERT_TRUE(bridged.has_value());
  EXPECT_EQ(*bridged, cv::Rect2d(400, 80, 24, 60));
}

TEST(Tracker, ReacquiringFollowsADetectionThatAssociatesAsAnUpdateWould) {
  PersonTracker updated, reacquired;
  for (PersonTracker* tracker : {&updated, &reacquired})
    (void)tracker->update({{{100, 100, 20, 50}, 0.8}});
  const std::vector<Detection> found = {{{400, 80, 24, 60}, 0.9}, {{104, 100, 20, 50}, 0.6}};
  EXPECT_EQ(reacquired.reacquire(found), updated.update(found));
  EXPECT_EQ(*reacquired.reacquire({}), *updated.update({}));  // nobody: bridged alike
}

TEST(Tracker, PrefersTheTrackedPersonOverADistractor) {
  PersonTracker tracker;
  (void)tracker.update({{{100, 100, 20, 50}, 0.8}});
  const auto box = tracker.update({{{400, 100, 20, 50}, 0.95}, {{101, 101, 20, 50}, 0.6}});
  ASSERT_TRUE(box.has_value());
  EXPECT_LT(box->x, 110);
}

}  // namespace
}  // namespace digfleet::perception

#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/range_detector.hpp"
#include "test_support.hpp"

namespace digfleet::perception {
namespace {

const fs::path kRangeModel = fs::path(DIGFLEET_SOURCE_DIR) / "models/range-detector.yml";

const fs::path kCnnModel = fs::path(DIGFLEET_SOURCE_DIR) / "models/cnn-detector.pt";
// The same network trained on four times the scenes (shipped beside it, not yet the default).
const fs::path kCnnScenesModel = fs::path(DIGFLEET_SOURCE_DIR) / "models/cnn-detector-scenes.pt";

template <typename Made>
std::unique_ptr<PersonDetector> or_throw(Made made) {
  if (!made) throw std::runtime_error(made.error().message);
  return std::move(made).value();
}

INSTANTIATE_TEST_SUITE_P(
    HyperRange, DetectorContract,
    ::testing::Values(Backend{"range", [] { return or_throw(make_range_detector(kRangeModel)); }},
                      Backend{"cnn", [] { return or_throw(make_cnn_detector(kCnnModel)); }},
                      Backend{"cnn_scenes",
                              [] { return or_throw(make_cnn_detector(kCnnScenesModel)); }},
                      Backend{"cnn_scenes_mirrored",
                              [] {
                                CnnDetectorOptions mirrored;
                                mirrored.mirror = true;
                                return or_throw(make_cnn_detector(kCnnScenesModel, mirrored));
                              }}),
    [](const auto& info) { return std::string(info.param.name); });

// People about 30 px tall, 28-31 m away: each shipped hyper-range model finds them.
class ShippedHyperRangeDetector : public ::testing::TestWithParam<Backend> {};

TEST_P(ShippedHyperRangeDetector, FindsAPersonAtThirtyMetres) {
  auto detector = GetParam().make();
  int found = 0;
  for (int k = 0; k < 4; ++k) {
    const auto frame = person_at(28.0 + k, 10 + k);
    const cv::Rect2d truth(frame.boxes[0].x, frame.boxes[0].y, frame.boxes[0].width,
                           frame.boxes[0].height);
    auto detections = detector->detect(frame.image);
    ASSERT_TRUE(detections.ok());
    for (const auto& d : *detections) found += iou(d.box, truth) >= 0.5 ? 1 : 0;
  }
  // People 30 px tall: Darknet (tiled) finds about 5 % of them at 30-50 m in detect-eval.
  EXPECT_GE(found, 3) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, ShippedHyperRangeDetector,
    ::testing::Values(Backend{"range", [] { return or_throw(make_range_detector(kRangeModel)); }},
                      Backend{"cnn", [] { return or_throw(make_cnn_detector(kCnnModel)); }},
                      Backend{"cnn_scenes",
                              [] { return or_throw(make_cnn_detector(kCnnScenesModel)); }}),
    [](const auto& info) { return std::string(info.param.name); });

// A search that averages each image with its mirror image answers a mirrored frame with the
// mirrored boxes and the same scores (640 px across: no padding, so the mirror is exact), and
// answers differently from the plain search, so the option is in effect.
TEST(CnnDetector, WithTheMirrorAMirroredFrameGetsTheMirroredBoxes) {
  CnnDetectorOptions options;
  options.mirror = true;
  auto detector = or_throw(make_cnn_detector(kCnnScenesModel, options));
  const auto frame = person_at(12.0, 2);
  ASSERT_EQ(frame.image.cols % 32, 0);
  cv::Mat mirrored;
  cv::flip(frame.image, mirrored, 1);
  const auto found = detector->detect(frame.image);
  const auto found_mirrored = detector->detect(mirrored);
  const auto plain = or_throw(make_cnn_detector(kCnnScenesModel))->detect(frame.image);
  ASSERT_TRUE(found.ok() && found_mirrored.ok() && plain.ok());
  ASSERT_FALSE(found->empty());
  ASSERT_EQ(found->size(), found_mirrored->size());
  for (std::size_t i = 0; i < found->size(); ++i) {
    const auto& a = (*found)[i].box;
    const auto& b = (*found_mirrored)[i].box;
    EXPECT_NEAR(b.x, frame.image.cols - a.x - a.width, 1e-3);
    EXPECT_NEAR(b.y, a.y, 1e-3);
    EXPECT_NEAR(b.width, a.width, 1e-3);
    EXPECT_NEAR(b.height, a.height, 1e-3);
    EXPECT_NEAR((*found_mirrored)[i].score, (*found)[i].score, 1e-5);
  }
  EXPECT_NE((*plain)[0].box, (*found)[0].box);
}

// A whole frame searched at several scales gives, with scale fusion, what non_maximum_fusion makes
// of each scale's own answers; without it, what non_maximum_suppression makes of them.
TEST(CnnDetector, FusesAPersonsBoxesAcrossTheSearchedScales) {
  const auto frame = person_at(12.0, 5);
  const auto at_scales = [&](std::vector<double> scales, double fusion) {
    CnnDetectorOptions options;
    options.scales = std::move(scales);
    options.scale_fusion_iou = fusion;
    auto found = or_throw(make_cnn_detector(kCnnScenesModel, options))->detect(frame.image);
    if (!found) throw std::runtime_error(found.error().message);
    return *found;
  };
  std::vector<Detection> each = at_scales({1.0}, 0);
  const auto half = at_scales({0.5}, 0);
  each.insert(each.end(), half.begin(), half.end());
  const CnnDetectorOptions defaults;
  auto expected_fused = non_maximum_fusion(each, defaults.nms_iou, 0.55);
  auto expected_plain = non_maximum_suppression(each, defaults.nms_iou);
  for (auto* list : {&expected_fused, &expected_plain}) {
    if (static_cast<int>(list->size()) > defaults.max_detections)
      list->resize(static_cast<std::size_t>(defaults.max_detections));
  }
  const auto fused = at_scales({1.0, 0.5}, 0.55), plain = at_scales({1.0, 0.5}, 0);
  ASSERT_FALSE(fused.empty());
  ASSERT_EQ(fused.size(), expected_fused.size());
  ASSERT_EQ(plain.size(), expected_plain.size());
  for (std::size_t i = 0; i < fused.size(); ++i) {
    EXPECT_EQ(fused[i].box, expected_fused[i].box) << i;
    EXPECT_EQ(fused[i].score, plain[i].score) << i;
    EXPECT_EQ(plain[i].box, expected_plain[i].box) << i;
  }
  EXPECT_NE(fused[0].box, plain[0].box);  // both scales saw the person: their boxes averaged
}

// A region around a tracked person is searched at one scale picked from region_scales (by
// default 1, 0.5 and 0.25), or from the whole frame's scales when they are empty: each answer is
// the network's at that scale on the cut, moved back into the frame.
TEST(CnnDetector, SearchesATrackedRegionAtItsOwnScalesWhenGiven) {
  const auto frame = person_at(24.0, 3);
  const cv::Rect2d truth(frame.boxes[0].x, frame.boxes[0].y, frame.boxes[0].width,
                         frame.boxes[0].height);
  const cv::Rect2d region = tracked_search_region(truth);
  ASSERT_LE(std::max(region.width, region.height), 128.0);  // fits the crop at scale 2
  const cv::Rect cut_rect(region & cv::Rect2d(0, 0, frame.image.cols, frame.image.rows));
  const cv::Mat cut = frame.image(cut_rect).clone();
  const auto at_one_scale = [&](double scale) {
    CnnDetectorOptions options;
    options.scales = {scale};
    auto found = or_throw(make_cnn_detector(kCnnModel, options))->detect(cut);
    if (!found) throw std::runtime_error(found.error().message);
    for (auto& d : *found) d.box += cv::Point2d(cut_rect.x, cut_rect.y);
    return *found;
  };
  const auto same = [](const std::vector<Detection>& a, const std::vector<Detection>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].box != b[i].box || a[i].score != b[i].score) return false;
    }
    return true;
  };
  auto frame_scales = or_throw(make_cnn_detector(kCnnModel))->detect_in(frame.image, region);
  CnnDetectorOptions enlarged;
  enlarged.region_scales = {2.0, 1.0, 0.5, 0.25};
  auto region_scales =
      or_throw(make_cnn_detector(kCnnModel, enlarged))->detect_in(frame.image, region);
  ASSERT_TRUE(frame_scales.ok() && region_scales.ok());
  const auto at_1 = at_one_scale(1.0), at_2 = at_one_scale(2.0);
  ASSERT_FALSE(at_1.empty());
  ASSERT_FALSE(same(at_1, at_2));  // the two scales answer differently, so the test can tell
  EXPECT_TRUE(same(*frame_scales, at_1));
  EXPECT_TRUE(same(*region_scales, at_2));
}

TEST(RangeDetector, TrainsOnATinyDatasetAndRoundTripsThroughItsFile) {
  testing_support::TempDir dir;
  const auto data = testing_support::write_clips(dir.path(), 6, 12, 320, 240);
  RangeTrainingOptions options;
  options.datasets = {data};
  options.frames_per_clip = 3;
  options.epochs = 3;
  options.rescorer_epochs = 3;
  options.hard_negative_frames = 6;
  auto model = train_range_detector(options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_GT(model->training_positives, 10);
  EXPECT_EQ(model->weights.size(), 505u);
  ASSERT_TRUE(model->save(dir.path() / "m.yml").ok());
  auto loaded = make_range_detector(dir.path() / "m.yml");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  auto direct = make_range_detector(*model);
  cv::Mat frame = person_at(6.0, 2).image;
  auto a = direct->detect(frame), b = (*loaded)->detect(frame);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_NEAR((*a)[i].box.x, (*b)[i].box.x, 1e-3);
}

TEST(RangeDetector, RejectsMissingAndForeignModelFiles) {
  auto missing = make_range_detector(fs::path("/nonexistent/range.yml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/range.yml: detector model file not found");
  testing_support::TempDir dir;
  std::ofstream(dir.path() / "other.yml") << "%YAML:1.0\n---\nkind: something-else\n";
  auto foreign = make_range_detector(dir.path() / "other.yml");
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.error().message.find("not a DiG-Fleet range detector model"),
            std::string::npos);
  RangeTrainingOptions none;
  EXPECT_FALSE(train_range_detector(none).ok());
}

}  // namespace
}  // namespace digfleet::perception

namespace digfleet::perception {
namespace {

TEST(DetectorFile, TheExtensionPicksTheKindAndEachFactoryMakesFreshDetectors) {
  for (const auto& [file, name] : {std::pair{kRangeModel, "range"}, std::pair{kCnnModel, "cnn"}}) {
    auto factory = load_detector_file(file);
    ASSERT_TRUE(factory.ok()) << factory.error().message;
    auto a = (*factory)(), b = (*factory)();
    EXPECT_EQ(a->name(), name);
    EXPECT_NE(a.get(), b.get());
    const auto frame = person_at(7.0, 3);
    auto found_a = a->detect(frame.image), found_b = b->detect(frame.image);
    ASSERT_TRUE(found_a.ok() && found_b.ok());
    ASSERT_EQ(found_a->size(), found_b->size()) << name;
    for (std::size_t i = 0; i < found_a->size(); ++i) {
      EXPECT_EQ((*found_a)[i].box, (*found_b)[i].box) << name << " detection " << i;
    }
  }
}

TEST(DetectorFile, AnUnknownExtensionOrAMissingFileIsNamed) {
  auto unknown = load_detector_file("/tmp/some-detector.onnx");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message,
            "/tmp/some-detector.onnx: unknown detector model kind (a range model is .yml, a cnn "
            "model .pt)");
  auto missing = load_detector_file("/nonexistent/d.pt");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/d.pt: detector model file not found");
  missing = load_detector_file("/nonexistent/d.yml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/d.yml: detector model file not found");
}

}  // namespace
}  // namespace digfleet::perception
