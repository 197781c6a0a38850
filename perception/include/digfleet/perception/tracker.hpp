#pragma once
// Keeps one person's box stable over a window: associates each frame's detections with the
// track (IoU and centre distance), smooths the box, predicts with constant velocity, and bridges
// frames where the detector missed.

#include <optional>
#include <vector>

#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception {

struct TrackerConfig {
  double min_iou = 0.1;        // association gate (or the centre within one box height)
  double smoothing = 0.5;      // weight of the new detection in the box (0..1)
  int max_missed_frames = 10;  // bridged by prediction; the track is lost after this
};

class PersonTracker {
 public:
  explicit PersonTracker(TrackerConfig config = {});
  // Updates with one frame's detections (best first); returns the tracked box, if any.
  std::optional<cv::Rect2d> update(const std::vector<Detection>& detections);
  // The same for detections of a search made because the track was missed where it was
  // expected (a whole-frame search): when none of them associates with the track, the track
  // restarts on the best of them instead of bridging the miss by prediction, which would carry
  // the box away at its last velocity while the person stands elsewhere in view.
  std::optional<cv::Rect2d> reacquire(const std::vector<Detection>& detections);
  bool lost() const { return !box_; }
  int missed_frames() const { return missed_; }

 private:
  TrackerConfig config_;
  std::optional<cv::Rect2d> box_;
  cv::Point2d velocity_{0, 0};
  int missed_ = 0;

  std::optional<cv::Rect2d> start(const Detection& best);
  cv::Rect2d prediction() const;  // the box moved on by its velocity (a track must exist)
  const Detection* associate(const cv::Rect2d& predicted,
                             const std::vector<Detection>& detections) const;
  std::optional<cv::Rect2d> follow(const cv::Rect2d& predicted, const Detection& match);
};

// Runs a tracker over every frame's detections.
std::vector<std::optional<cv::Rect2d>> track_boxes(
    const std::vector<std::vector<Detection>>& per_frame, TrackerConfig config = {});

// A window's tracked boxes made steady, so that detector jitter between frames does not read as
// motion in the crops: each centre moves to the least-squares line through the centres over the
// frame index (a person walking across stays framed), each size to the median width and height.
// Frames without a box stay without; fewer than two boxes are returned as they are. (pure)
std::vector<std::optional<cv::Rect2d>> steady_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes);

}  // namespace digfleet::perception
