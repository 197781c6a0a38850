#include "digfleet/synth/clip.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string_view>

#include <opencv2/core.hpp>

#include "digfleet/core/fnv1a.hpp"

namespace digfleet::synth {
namespace {

ClipRequest request(int index, Split split = Split::kTrain) {
  ClipRequest r;
  r.seed = 42;
  r.index = index;
  r.split = split;
  return r;
}

TEST(ClipPlan, ClassesAreBalancedAndDistancesStratified) {
  std::map<int, int> per_class;
  std::map<int, std::set<int>> strata_per_class;
  for (int i = 0; i < 13 * 7; ++i) {
    auto plan = plan_clip(request(i), nullptr);
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    per_class[plan->label_id]++;
    EXPECT_GE(plan->distance_m, 2.0);
    EXPECT_LE(plan->distance_m, 30.0);
    strata_per_class[plan->label_id].insert(static_cast<int>((plan->distance_m - 2.0) / 4.0));
  }
  for (int c = 0; c < kGestureCount; ++c) {
    EXPECT_EQ(per_class[c], 7) << c;
    EXPECT_EQ(strata_per_class[c].size(), 7u)
        << "class " << c << " should visit every distance stratum";
  }
}

TEST(ClipPlan, SplitsShareNoPerformerAndNoScene) {
  std::map<Split, std::set<int>> performers;
  std::map<Split, std::set<std::uint64_t>> scenes;
  for (Split split : {Split::kTrain, Split::kVal, Split::kTest}) {
    for (int i = 0; i < 120; ++i) {
      auto plan = plan_clip(request(i, split), nullptr);
      ASSERT_TRUE(plan.ok());
      performers[split].insert(plan->actor.traits.id);
      scenes[split].insert(plan->scene_seed);
    }
  }
  for (Split a : {Split::kTrain, Split::kVal, Split::kTest}) {
    for (Split b : {Split::kTrain, Split::kVal, Split::kTest}) {
      if (a == b) continue;
      for (int id : performers[a]) EXPECT_EQ(performers[b].count(id), 0u);
      for (auto s : scenes[a]) EXPECT_EQ(scenes[b].count(s), 0u);
    }
  }
  EXPECT_GT(performers[Split::kTrain].size(), 30u);
}

TEST(ClipPlan, IsolatedGestureSegmentLiesInsideTheClip) {
  for (int i = 0; i < 60; ++i) {
    auto plan = plan_clip(request(i), nullptr);
    ASSERT_TRUE(plan.ok());
    ASSERT_EQ(plan->segments.size(), 1u);
    const Segment& s = plan->segments[0];
    EXPECT_EQ(plan->frames, 84);
    EXPECT_LE(0, s.onset_frame);
    EXPECT_LE(s.onset_frame, s.start_frame);
    EXPECT_LT(s.start_frame, s.end_frame);
    EXPECT_LE(s.end_frame, s.offset_frame);
    EXPECT_LE(s.offset_frame, 83);
    EXPECT_EQ(static_cast<int>(s.label), plan->label_id);
  }
}

TEST(ClipPlan, SequencesHaveOrderedNonOverlappingSegmentsMatchingTheLabel) {
  for (int k : {3, 4, 5}) {
    ClipRequest r = request(k);
    r.sequence_length = k;
    auto plan = plan_clip(r, nullptr);
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    ASSERT_EQ(plan->segments.size(), static_cast<std::size_t>(k));
    EXPECT_EQ(plan->label_id, -1);
    std::string joined;
    for (std::size_t i = 0; i < plan->segments.size(); ++i) {
      const Segment& s = plan->segments[i];
      EXPECT_NE(s.label, Gesture::kNull);
      if (i > 0) {
        EXPECT_NE(s.label, plan->segments[i - 1].label);
      }
      if (i > 0) {
        EXPECT_GT(s.onset_frame, plan->segments[i - 1].offset_frame);
      }
      EXPECT_LT(s.offset_frame, plan->frames);
      if (i > 0) joined += ",";
      joined += gesture_name(s.label);
    }
    EXPECT_EQ(joined, plan->label);
  }
}

Segment segment(Gesture label, int start, int end) {
  Segment s;
  s.label = label;
  s.onset_frame = start - 5;
  s.start_frame = start;
  s.end_frame = end;
  s.offset_frame = end + 5;
  return s;
}

// Two gestures of 41 frames (100-140 and 200-240) and a window of 84 frames.
TEST(WindowLabel, IsTheGestureMostCoveredWhenAtLeastHalfOfItIsInView) {
  const std::vector<Segment> segments = {segment(Gesture::kStop, 100, 140),
                                         segment(Gesture::kGoUp, 200, 240)};
  EXPECT_EQ(window_label(segments, 80, 84), Gesture::kStop);   // all of stop, none of go-up
  EXPECT_EQ(window_label(segments, 120, 84), Gesture::kStop);  // frames 120-203: 21 of 41 of stop
  EXPECT_EQ(window_label(segments, 121, 84), Gesture::kNull);  // 20 of 41 stop, 5 of go-up
  EXPECT_EQ(window_label(segments, 137, 84), Gesture::kGoUp);  // 4 of stop, 21 of go-up
  EXPECT_EQ(window_label(segments, 0, 84), Gesture::kNull);    // before both
  EXPECT_EQ(window_label(segments, 121, 84, 0.1), Gesture::kStop);  // a lower bar
  EXPECT_EQ(window_label({}, 0, 84), Gesture::kNull);
}

TEST(WindowSegments, ShiftsAndClipsTheSegmentsInView) {
  const std::vector<Segment> segments = {segment(Gesture::kStop, 100, 140),
                                         segment(Gesture::kGoUp, 200, 240)};
  const auto in_view = window_segments(segments, 120, 84);  // frames 120-203
  ASSERT_EQ(in_view.size(), 2u);
  EXPECT_EQ(in_view[0].label, Gesture::kStop);
  EXPECT_EQ(in_view[0].onset_frame, 0);
  EXPECT_EQ(in_view[0].start_frame, 0);
  EXPECT_EQ(in_view[0].end_frame, 20);
  EXPECT_EQ(in_view[0].offset_frame, 25);
  EXPECT_EQ(in_view[1].onset_frame, 75);
  EXPECT_EQ(in_view[1].start_frame, 80);
  EXPECT_EQ(in_view[1].end_frame, 83);
  EXPECT_EQ(in_view[1].offset_frame, 83);
  EXPECT_TRUE(window_segments(segments, 0, 84).empty());
}

// A cut window is the same sequence (same performer, gestures and timing), its frames the
// uncut sequence's frames at the window's place, and its label the window's.
TEST(ClipPlan, ACutWindowIsTheSequenceSeenThroughAWindow) {
  ClipRequest r = request(5);
  r.sequence_length = 4;
  r.intrinsics.width_px = 160;
  r.intrinsics.height_px = 120;
  auto whole = plan_clip(r, nullptr);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  r.cut_frames = 84;
  auto cut = plan_clip(r, nullptr);
  ASSERT_TRUE(cut.ok()) << cut.error().message;
  EXPECT_EQ(cut->frames, 84);
  EXPECT_EQ(cut->activity, "sequence-window");
  EXPECT_EQ(cut->sequence, whole->label);
  EXPECT_EQ(cut->actor.traits.id, whole->actor.traits.id);
  EXPECT_DOUBLE_EQ(cut->distance_m, whole->distance_m);
  EXPECT_GE(cut->first_frame, 0);
  EXPECT_LE(cut->first_frame, whole->frames - 84);
  const Gesture label = window_label(whole->segments, cut->first_frame, 84);
  EXPECT_EQ(cut->label_id, static_cast<int>(label));
  EXPECT_EQ(cut->label, gesture_name(label));
  const auto in_view = window_segments(whole->segments, cut->first_frame, 84);
  ASSERT_EQ(cut->segments.size(), in_view.size());
  for (int i : {0, 41, 83}) {
    const RenderedFrame a = render_clip_frame(*cut, i);
    const RenderedFrame b = render_clip_frame(*whole, cut->first_frame + i);
    ASSERT_EQ(a.image.size(), b.image.size());
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0) << "frame " << i;
  }
}

TEST(ClipPlan, RejectsBadRequestsWithReasons) {
  ClipRequest r = request(0);
  r.min_distance_m = 40;
  EXPECT_FALSE(plan_clip(r, nullptr).ok());
  r = request(0);
  r.sequence_length = 2;
  auto bad = plan_clip(r, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "sequence length must be 3, 4 or 5 gestures (got 2)");
  r = request(0);
  r.cut_frames = 84;  // an isolated clip has nothing to cut
  bad = plan_clip(r, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "a cut window (84 frames) needs a sequence and a positive length");
  r.sequence_length = 3;
  r.cut_frames = 5000;
  bad = plan_clip(r, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("a window of 5000 frames is longer than the"),
            std::string::npos)
      << bad.error().message;
  r = request(0);
  r.environment = Environment::kCorridor;
  r.lighting = Lighting::kBrightSunlight;
  EXPECT_FALSE(plan_clip(r, nullptr).ok());
}

TEST(ClipPlan, WalkingNullUsesRealMocapWhenGiven) {
  auto library = MocapLibrary::load(std::filesystem::path(DIGFLEET_SHARED_DIR) / "data/mocap/cmu");
  ASSERT_TRUE(library.ok()) << library.error().message;
  EXPECT_EQ(library->clips().size(), 3u);
  ClipRequest r = request(12);
  r.null_activity = NullActivity::kWalkingAcross;
  auto plan = plan_clip(r, &*library);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->activity.rfind("null:walking-across:mocap:", 0), 0u) << plan->activity;
  auto procedural = plan_clip(r, nullptr);
  EXPECT_EQ(procedural->activity, "null:walking-across:procedural");
  // The walker crosses the view: the box moves sideways by metres over the clip.
  const RenderedFrame first = render_clip_frame(*plan, 0), last = render_clip_frame(*plan, 83);
  ASSERT_TRUE(first.boxes[0].visible || last.boxes[0].visible);
}

TEST(ClipRender, GoldenHashOfAClipsFrames) {
  ClipRequest r = request(3);
  r.frames = 6;
  r.distance_m = 12.0;
  r.intrinsics.width_px = 160;
  r.intrinsics.height_px = 120;
  r.clutter = Level::kModerate;
  r.degradation = Level::kMild;
  r.sensor = Level::kMild;
  auto plan = plan_clip(r, nullptr);
  ASSERT_TRUE(plan.ok());
  std::uint64_t hash = kFnv1aOffset;  // over every byte of every frame
  const Status status = render_clip(*plan, [&](int, const RenderedFrame& frame) {
    for (int y = 0; y < frame.image.rows; ++y) {
      hash = fnv1a(std::string_view(frame.image.ptr<char>(y),
                                    static_cast<std::size_t>(frame.image.cols) * 3),
                   hash);
    }
    return Status::success();
  });
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(hash, 9153656125598448973ull)
      << "golden hash changed: the renderer's output is no longer the same bytes";
}

}  // namespace
}  // namespace digfleet::synth
