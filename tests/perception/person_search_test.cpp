#include "digfleet/perception/person_search.hpp"

#include <gtest/gtest.h>

#include <string>

#include "centre_detector.hpp"
#include "placed_detector.hpp"

namespace digfleet::perception {
namespace {

using testing_support::CountingCentreDetector;
using testing_support::numbered_frames;
using testing_support::PlacedDetector;

const cv::Mat kFrame(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));

TEST(PersonSearch, SearchesTheFirstFrameWholeAndLaterOnesAroundTheTrackedBox) {
  CountingCentreDetector detector;
  PersonSearch person(detector, {});
  auto first = person.next(kFrame);
  ASSERT_TRUE(first.ok()) << first.error().message;
  // The whole frame's centre person: 64 x 144 px at (128, 48), taken as the track's first box.
  EXPECT_EQ(*first, cv::Rect2d(128, 48, 64, 144));
  EXPECT_EQ(person.last_seen(), cv::Rect2d(128, 48, 64, 144));
  for (int frame = 1; frame < 3; ++frame) {
    auto box = person.next(kFrame);
    ASSERT_TRUE(box.ok()) << box.error().message;
    ASSERT_TRUE(box->has_value());
    // Found at the centre of the region around the last box: near the frame's centre still.
    EXPECT_NEAR((*box)->x + (*box)->width / 2, 160, 2);
    EXPECT_NEAR((*box)->y + (*box)->height / 2, 120, 2);
  }
  EXPECT_EQ(detector.whole_frame_searches, 1);
  EXPECT_EQ(detector.region_searches, 2);
}

TEST(PersonSearch, BridgesOneRegionMissAndSearchesTheWholeFrameAfterTheSecond) {
  CountingCentreDetector detector;
  detector.missed_region_searches = {1, 2};  // frames 2 and 3 miss around the person
  PersonSearch person(detector, {});
  ASSERT_TRUE(person.next(kFrame).ok());  // frame 1: whole
  auto bridged = person.next(kFrame);     // frame 2: region miss, the tracker predicts
  ASSERT_TRUE(bridged.ok());
  EXPECT_TRUE(bridged->has_value());
  EXPECT_EQ(detector.whole_frame_searches, 1);
  auto found = person.next(kFrame);  // frame 3: region miss again, then the whole frame
  ASSERT_TRUE(found.ok());
  EXPECT_TRUE(found->has_value());
  EXPECT_EQ(detector.whole_frame_searches, 2);
  EXPECT_EQ(detector.region_searches, 2);
}

TEST(PersonSearch, OneMissBeforeTheWholeFrameWhenConfiguredSo) {
  CountingCentreDetector detector;
  detector.missed_region_searches = {1};
  PersonSearchConfig config;
  config.region_misses_before_whole_frame = 1;
  PersonSearch person(detector, config);
  ASSERT_TRUE(person.next(kFrame).ok());
  ASSERT_TRUE(person.next(kFrame).ok());
  EXPECT_EQ(detector.whole_frame_searches, 2);
  EXPECT_EQ(detector.region_searches, 1);
}

TEST(PersonSearch, StartsAroundAKnownBoxWithoutAWholeFrameSearch) {
  CountingCentreDetector detector;
  PersonSearch person(detector, {}, cv::Rect2d(100, 40, 60, 150));
  auto box = person.next(kFrame);
  ASSERT_TRUE(box.ok());
  EXPECT_TRUE(box->has_value());
  EXPECT_EQ(detector.whole_frame_searches, 0);
  EXPECT_EQ(detector.region_searches, 1);
}

TEST(PersonSearch, FindsNobodyWhenNobodyIsThereSearchingEveryFrameWhole) {
  CountingCentreDetector detector(/*sees_someone=*/false);
  PersonSearch person(detector, {});
  for (int frame = 0; frame < 4; ++frame) {
    auto box = person.next(kFrame);
    ASSERT_TRUE(box.ok());
    EXPECT_FALSE(box->has_value());
  }
  EXPECT_EQ(detector.whole_frame_searches, 4);
  EXPECT_EQ(detector.region_searches, 0);
  EXPECT_FALSE(person.last_seen().has_value());
}

TEST(PersonSearch, RememberedDetectionsCountAsFound) {
  CountingCentreDetector detector;
  detector.missed_region_searches = {1, 2};
  PersonSearch person(detector, {});
  ASSERT_TRUE(person.next(kFrame).ok());  // whole
  ASSERT_TRUE(person.next(kFrame).ok());  // region miss 1
  const auto remembered = person.follow({{cv::Rect2d(128, 48, 64, 144), 0.9}}, true);
  EXPECT_TRUE(remembered.has_value());
  ASSERT_TRUE(person.next(kFrame).ok());  // region miss, the first in a row again: bridged
  EXPECT_EQ(detector.whole_frame_searches, 1);
  EXPECT_EQ(detector.region_searches, 2);
}

// Answers each whole-frame search and each region search with the next of its scripted lists
// (nobody once a list runs out).
class ScriptedDetector final : public PersonDetector {
 public:
  Result<std::vector<Detection>> detect(const cv::Mat&) override { return next(whole_frame); }
  Result<std::vector<Detection>> detect_in(const cv::Mat&, const cv::Rect2d&) override {
    return next(region);
  }
  std::string name() const override { return "scripted"; }

  std::vector<std::vector<Detection>> whole_frame, region;

 private:
  static std::vector<Detection> next(std::vector<std::vector<Detection>>& script) {
    if (script.empty()) return {};
    auto answer = script.front();
    script.erase(script.begin());
    return answer;
  }
};

// Frames 1-4 of a track that starts on A and moves 4 px, then is missed twice around A, then is
// searched whole and found at B only; what `next` returns at frame 4.
cv::Rect2d fourth_box(const cv::Rect2d& a, const cv::Rect2d& b, bool reacquire) {
  ScriptedDetector detector;
  detector.whole_frame = {{{a, 0.6}}, {{b, 0.8}}};
  detector.region = {{{cv::Rect2d(a.x + 4, a.y, a.width, a.height), 0.6}}, {}, {}};
  PersonSearchConfig config;
  config.reacquire = reacquire;
  PersonSearch person(detector, config);
  for (int frame = 1; frame < 4; ++frame) EXPECT_TRUE(person.next(kFrame).ok());
  auto fourth = person.next(kFrame);
  EXPECT_TRUE(fourth.ok());
  return fourth.ok() && fourth->has_value() ? **fourth : cv::Rect2d();
}

TEST(PersonSearch, ByDefaultAWholeFrameSearchAfterRegionMissesOnlyOffersItsFindsToTheTrack) {
  const cv::Rect2d a(20, 40, 30, 90), b(250, 60, 30, 90);
  // A at x = 20, then found at 24: smoothed to 22 with a velocity of 1 px a frame; bridged to 23
  // and on to 24, since B does not associate with the track.
  EXPECT_EQ(fourth_box(a, b, /*reacquire=*/false), cv::Rect2d(24, 40, 30, 90));
}

TEST(PersonSearch, AWholeFrameSearchAfterRegionMissesMovesTheTrackToWhomItFindsWhenReacquiring) {
  // A might be a person-shaped post; B is found far from A's predicted box.
  const cv::Rect2d a(20, 40, 30, 90), b(250, 60, 30, 90);
  EXPECT_EQ(fourth_box(a, b, /*reacquire=*/true), b);  // restarted on B, not smoothed towards it
}

TEST(PersonSearch, AWholeFrameSearchAfterRegionMissesKeepsATrackItConfirms) {
  // The whole-frame search finds the tracked person again (and someone else, scored higher):
  // the track follows its own person, smoothed as usual.
  const cv::Rect2d a(20, 40, 30, 90), other(250, 60, 30, 90);
  ScriptedDetector detector;
  detector.whole_frame = {{{a, 0.6}}, {{other, 0.9}, {cv::Rect2d(22, 40, 30, 90), 0.6}}};
  detector.region = {{}, {}};
  PersonSearchConfig config;
  config.reacquire = true;
  PersonSearch person(detector, config);
  ASSERT_TRUE(person.next(kFrame).ok());  // whole: A
  ASSERT_TRUE(person.next(kFrame).ok());  // region miss: bridged
  auto kept = person.next(kFrame);        // region miss, then the whole frame
  ASSERT_TRUE(kept.ok());
  ASSERT_TRUE(kept->has_value());
  EXPECT_EQ(**kept, cv::Rect2d(21, 40, 30, 90));  // half-way from A (still) to its new box
}

TEST(AcquisitionConfig, TriesThreeCandidateTracksScoredByTheirMeanDetectorScore) {
  const AcquisitionConfig config;
  EXPECT_EQ(config.candidate_tracks, 3);
  EXPECT_EQ(config.track_motion_weight, 0.0);
  EXPECT_EQ(config.track_drift_weight, 0.0);
}

TEST(CandidateTrackScore, AddsTheWeightedMotionAndSubtractsTheWeightedDrift) {
  AcquisitionConfig config;
  config.full_motion_grey = 4;
  config.track_motion_weight = 0.2;
  config.track_drift_weight = 0.25;
  // 0.5 + 0.2 * (2 / 4) - 0.25 * 0.4
  EXPECT_DOUBLE_EQ(candidate_track_score({0.5, 2.0, 0.4}, config), 0.5 + 0.1 - 0.1);
  // Motion counts in full from full_motion_grey on.
  EXPECT_DOUBLE_EQ(candidate_track_score({0.5, 12.0, 0.0}, config), 0.7);
  // Without weights the score is the track's mean detector score.
  EXPECT_DOUBLE_EQ(candidate_track_score({0.375, 12.0, 3.0}, {}), 0.375);
}

// A bystander at the left who outscores the gesturing person in the first frame, and then
// scores lower than the person in the four frames after it.
std::vector<PlacedDetector::Person> bystander_and_person() {
  const cv::Rect2d bystander(40, 200, 20, 60), person(400, 150, 40, 120);
  return {{std::vector<cv::Rect2d>(5, bystander), {0.8, 0.4, 0.4, 0.4, 0.4}},
          {std::vector<cv::Rect2d>(5, person), {0.7, 0.7, 0.7, 0.7, 0.7}}};
}

TEST(FollowPerson, WithOneCandidateFollowsTheFramesAsPersonSearchDoes) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  const auto frames = numbered_frames(5);
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 1;
  auto followed = follow_person(detector, config, frames);
  ASSERT_TRUE(followed.ok()) << followed.error().message;
  PlacedDetector again;
  again.people = bystander_and_person();
  PersonSearch person(again, config);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    auto box = person.next(frames[k]);
    ASSERT_TRUE(box.ok());
    EXPECT_EQ(followed->boxes[k], *box) << "frame " << k;
  }
  EXPECT_EQ(followed->boxes[0], cv::Rect2d(40, 200, 20, 60));  // the bystander, best at first
  EXPECT_EQ(followed->tracks_tried, 1);
  EXPECT_EQ(followed->last_seen, person.last_seen());
  EXPECT_EQ(detector.whole_frame_searches, again.whole_frame_searches);
  EXPECT_EQ(detector.region_searches, again.region_searches);
}

TEST(FollowPerson, KeepsTheCandidateTrackWithTheBestMeanScore) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 3;  // only two people to try
  auto followed = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(followed.ok()) << followed.error().message;
  EXPECT_EQ(followed->tracks_tried, 2);
  // The person's track scores 0.7 a frame, the bystander's (0.8 + 4 * 0.4) / 5 = 0.48.
  for (const auto& box : followed->boxes) EXPECT_EQ(box, cv::Rect2d(400, 150, 40, 120));
  EXPECT_EQ(followed->last_seen, cv::Rect2d(400, 150, 40, 120));
  EXPECT_EQ(followed->detections[0].front().box, cv::Rect2d(400, 150, 40, 120));
  EXPECT_EQ(detector.whole_frame_searches, 1);  // one, shared by both candidates
  EXPECT_EQ(detector.region_searches, 8);       // four frames for each
}

TEST(FollowPerson, AKnownBoxIsFollowedWithoutCandidates) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 3;
  auto followed =
      follow_person(detector, config, numbered_frames(5), {}, cv::Rect2d(40, 200, 20, 60));
  ASSERT_TRUE(followed.ok());
  EXPECT_EQ(followed->tracks_tried, 1);
  EXPECT_EQ(detector.whole_frame_searches, 0);
  EXPECT_EQ(followed->boxes[4], cv::Rect2d(40, 200, 20, 60));
}

TEST(FollowPerson, FramesWithRememberedDetectionsAreFollowedWithoutASearch) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  const cv::Rect2d person(400, 150, 40, 120);
  std::vector<std::optional<std::vector<Detection>>> remembered(5);
  remembered[1] = remembered[2] = std::vector<Detection>{{person, 0.7}};
  auto followed = follow_person(detector, {}, numbered_frames(5), {}, person, remembered);
  ASSERT_TRUE(followed.ok());
  EXPECT_EQ(detector.whole_frame_searches, 0);
  EXPECT_EQ(detector.region_searches, 3);  // frames 0, 3 and 4
  ASSERT_EQ(followed->detections[1].size(), 1U);
  EXPECT_EQ(followed->detections[1].front().box, person);
  for (const auto& box : followed->boxes) EXPECT_EQ(box, person);
}

TEST(FollowPerson, TheDriftWeightPrefersWhoStandsToWhoWalksAcross) {
  PlacedDetector detector;
  std::vector<cv::Rect2d> walking;
  for (int k = 0; k < 5; ++k) walking.push_back({100.0 + 8 * k, 200, 20, 60});  // 8 px a frame
  const cv::Rect2d standing(450, 150, 40, 120);
  detector.people = {{walking, std::vector<double>(5, 0.6)},
                     {std::vector<cv::Rect2d>(5, standing), {0.5, 0.55, 0.55, 0.55, 0.55}}};
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 2;
  auto by_score = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(by_score.ok());
  EXPECT_NE(by_score->boxes[0], standing);      // the walker scores more
  config.acquisition.track_drift_weight = 0.5;  // about half a height: 0.25 off the walker
  auto by_drift = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(by_drift.ok());
  EXPECT_EQ(by_drift->boxes[0], standing);
  EXPECT_EQ(by_drift->boxes[4], standing);
}

TEST(FollowPerson, ACandidateWhoIsNotFoundAgainCostsNoWholeFrameSearch) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  std::fill(detector.people[0].scores.begin() + 1, detector.people[0].scores.end(), 0.0);
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 2;
  auto followed = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(followed.ok());
  EXPECT_EQ(followed->boxes[4], cv::Rect2d(400, 150, 40, 120));
  EXPECT_EQ(detector.whole_frame_searches, 1);  // the bystander's misses searched no frame whole
  EXPECT_EQ(detector.region_searches, 8);
}

TEST(FollowPerson, TheTrackKeptIsFollowedAgainAsConfiguredWhenItWasMissedThatOften) {
  // The person is missed in frames 2 and 3 (two region misses in a row: the configured search
  // then searches the frame whole); the bystander is gone after frame 0.
  const auto people = [] {
    auto p = bystander_and_person();
    std::fill(p[0].scores.begin() + 1, p[0].scores.end(), 0.0);
    p[1].scores[2] = p[1].scores[3] = 0;
    return p;
  }();
  PlacedDetector detector;
  detector.people = people;
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 2;
  auto followed = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(followed.ok());
  // As one track started on the person and searched as configured would have gone.
  PlacedDetector alone;
  alone.people = {people[1]};
  config.acquisition.candidate_tracks = 1;
  auto expected = follow_person(alone, config, numbered_frames(5));
  ASSERT_TRUE(expected.ok());
  for (std::size_t k = 1; k < 5; ++k) {
    EXPECT_EQ(followed->boxes[k], expected->boxes[k]) << "frame " << k;
    EXPECT_EQ(followed->detections[k].size(), expected->detections[k].size()) << "frame " << k;
  }
  EXPECT_EQ(detector.whole_frame_searches, 2);  // the first frame's, and frame 3's
}

TEST(FollowPerson, ForksAtTheFirstFrameThatFindsAnyone) {
  PlacedDetector detector;
  detector.people = bystander_and_person();
  for (auto& p : detector.people) p.scores[0] = p.scores[1] = 0;  // nobody in frames 0 and 1
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 2;
  auto followed = follow_person(detector, config, numbered_frames(5));
  ASSERT_TRUE(followed.ok());
  EXPECT_FALSE(followed->boxes[0].has_value());
  EXPECT_FALSE(followed->boxes[1].has_value());
  EXPECT_EQ(followed->boxes[2], cv::Rect2d(400, 150, 40, 120));  // 0.7 against 0.4 from here
  EXPECT_EQ(followed->tracks_tried, 2);
  EXPECT_EQ(detector.whole_frame_searches, 3);
}

TEST(FollowPerson, FindsNobodyInFramesWithNobody) {
  PlacedDetector detector;
  PersonSearchConfig config;
  config.acquisition.candidate_tracks = 3;
  auto followed = follow_person(detector, config, numbered_frames(3));
  ASSERT_TRUE(followed.ok());
  for (const auto& box : followed->boxes) EXPECT_FALSE(box.has_value());
  EXPECT_FALSE(followed->last_seen.has_value());
  EXPECT_EQ(detector.whole_frame_searches, 3);
}

}  // namespace
}  // namespace digfleet::perception
