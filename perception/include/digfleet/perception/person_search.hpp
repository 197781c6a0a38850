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
};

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

// Where a frame is searched for a person tracked at `last`: a region around its centre 3x its
// width and 1.8x its height (the extended arm and a step's motion), at least 96 px each way, in
// frame pixels (not clipped to the frame). (pure)
cv::Rect2d tracked_search_region(const cv::Rect2d& last);

}  // namespace digfleet::perception
