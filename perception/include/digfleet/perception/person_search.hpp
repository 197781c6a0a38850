#pragma once
// Follows one person through a sequence of frames, as the front end does over a window's
// representative frames: each frame is searched around the tracked box first, and whole when
// nobody is tracked yet or the person has been missed there `region_misses_before_whole_frame`
// times in a row; the tracker smooths the box and bridges the misses (and, when configured so, a
// whole-frame search that finds the person elsewhere moves the track there).

#include <optional>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/person_detector.hpp"
#include "digfleet/perception/tracker.hpp"

namespace digfleet::perception {

// Which of a whole-frame search's detections the track starts on (or moves to): the highest
// score + motion_weight * min(1, motion / full_motion_grey), with the motion between the frame
// and a reference frame (box_motion) when one is given; motion_weight 0: the highest score.
struct AcquisitionConfig {
  double motion_weight = 0.0;
  double full_motion_grey = 8.0;  // grey levels (0..255) of mean change that count in full
  // Tracks tried when nobody is tracked yet (follow_person): the best `candidate_tracks`
  // detections of the first whole-frame search that finds anyone are each followed through the
  // rest of the frames, and the track kept is the one with the best candidate_track_score. A
  // bystander standing or walking nearby can outscore the person gesturing in one frame (6 % of
  // the test clips were followed on someone else from start to end). 1: the best detection at
  // once. Three tracks, scored by the mean detector score alone, lost 8 of the 500 validation
  // clips against 21 with one; five lost 9, and the motion and drift terms lost more
  // (docs/results.md).
  int candidate_tracks = 3;
  double track_motion_weight = 0.0;  // of the track's mean box motion, min(1, m / full_motion_grey)
  double track_drift_weight = 0.0;   // per box height the track's centre moved, first to last
};

// Whether the acquisition weighs motion anywhere (at a whole-frame search or over a candidate
// track), so that each frame needs the frame it is compared with. (pure)
bool uses_motion(const AcquisitionConfig& config);

struct PersonSearchConfig {
  TrackerConfig tracker;
  // A tracked person missed by this many region searches in a row is looked for in the whole
  // frame; fewer misses are bridged by the tracker (the detector's score for a small person dips
  // below its threshold now and then, and a whole-frame search costs ~20 region searches).
  // 1: the whole frame at the first miss.
  int region_misses_before_whole_frame = 2;
  AcquisitionConfig acquisition;
  // true: the detections of a whole-frame search made after region misses restart the track on
  // the best of them when none associates with it (PersonTracker::reacquire), instead of being
  // offered to the track alone while it bridges the misses by prediction. Off by default: on the
  // detection test splits it changed no band by more than a clip (docs/results.md).
  bool reacquire = false;
};

class PersonSearch {
 public:
  // `detector` must outlive the search; `last_seen` is where the person was last tracked, if
  // known (a stream's previous window), so the first frame is searched around it.
  PersonSearch(PersonDetector& detector, PersonSearchConfig config,
               std::optional<cv::Rect2d> last_seen = std::nullopt);

  // One frame's detections, searched as above (best first; empty when nobody was found).
  // `reference`, a nearby frame of the same size (or empty), ranks a whole-frame search's
  // detections by motion too (AcquisitionConfig).
  Result<std::vector<Detection>> search(const cv::Mat& bgr, const cv::Mat& reference = {});
  // Feeds one frame's detections to the tracker; returns the tracked box (bridged by prediction
  // across misses; nothing when the person is lost). With `reacquire`, detections of a
  // whole-frame search made after region misses restart the track on the best of them when
  // none associates with it. `remembered`: the detections were found
  // for this frame before (a stream's earlier window), which counts as found.
  std::optional<cv::Rect2d> follow(const std::vector<Detection>& detections,
                                   bool remembered = false);
  // search() then follow(): the person's box in the next frame of the sequence.
  Result<std::optional<cv::Rect2d>> next(const cv::Mat& bgr, const cv::Mat& reference = {});

  // The last tracked box (the one given at construction until a frame is followed).
  const std::optional<cv::Rect2d>& last_seen() const { return last_; }

 private:
  PersonDetector& detector_;
  PersonSearchConfig config_;
  PersonTracker tracker_;
  std::optional<cv::Rect2d> last_;
  int region_misses_ = 0;        // in a row, around last_
  bool searched_again_ = false;  // the last search() was whole-frame after region misses
};

// What one candidate track did over the frames it was followed through.
struct CandidateTrack {
  double mean_score = 0;     // the detector's score for the followed box, 0 where it was missed
  double mean_motion = 0;    // box_motion() of the followed box, grey levels, over frames with one
  double drift_heights = 0;  // the centre's move from the first box to the last, in box heights
};

// score + track_motion_weight * min(1, motion / full_motion_grey) - track_drift_weight * drift.
// (pure)
double candidate_track_score(const CandidateTrack& track, const AcquisitionConfig& config);

// A sequence of frames followed as PersonSearch does, frame by frame.
struct FollowedPerson {
  std::vector<std::vector<Detection>> detections;  // each frame's search, best first
  std::vector<std::optional<cv::Rect2d>> boxes;    // each frame's tracked box
  std::optional<cv::Rect2d> last_seen;
  int tracks_tried = 1;  // candidate tracks followed (1: none forked)
};

// The person followed through `frames`, in order. With `last_seen` the search starts around it
// and goes on as PersonSearch::next does. Without it, and with
// config.acquisition.candidate_tracks > 1, the first frame whose whole-frame search finds
// anyone forks one track per candidate (best first), each followed to the last frame, and the
// track with the highest candidate_track_score is returned (the first of equal ones). The
// candidates are followed with region searches alone (no whole-frame search after misses); the
// track kept is followed again as configured when it was missed that often.
// `references`: the frame each frame is compared with for motion (empty Mats, or an empty
// vector, where there is none). `remembered`: detections found for a frame before (a stream's
// earlier windows), followed as found instead of searching the frame again (PersonSearch::follow
// with `remembered`); candidate tracks search every frame.
Result<FollowedPerson> follow_person(
    PersonDetector& detector, const PersonSearchConfig& config, const std::vector<cv::Mat>& frames,
    const std::vector<cv::Mat>& references = {}, std::optional<cv::Rect2d> last_seen = std::nullopt,
    const std::vector<std::optional<std::vector<Detection>>>& remembered = {});

// Where a frame is searched for a person tracked at `last`: a region around its centre 3x its
// width and 1.8x its height (the extended arm and a step's motion), at least 96 px each way, in
// frame pixels (not clipped to the frame). (pure)
cv::Rect2d tracked_search_region(const cv::Rect2d& last);

}  // namespace digfleet::perception
