#pragma once
// The CNN person detector's training samples: augmented square crops of generated frames, and
// a detector's own confusers in them (hard negatives) to cut some crops around (private: no
// torch).

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/core/rng.hpp"
#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception::detector {

struct TrainingFrame {
  cv::Mat bgr;
  std::vector<cv::Rect2d> people;  // empty when the person is out of view (frame pixels)
};

// One augmented training crop (crop x crop pixels) of a frame. A person taller than 0.8 of the
// crop (closer than about 5 m) is shrunk to that, as a farther person would look, and the whole
// frame with them. The crop is cut at a random position that holds `confuser` whole (frame
// pixels; where it fits) when one is given, and otherwise three times in four one that holds the
// person, else anywhere; a person cut by the crop's edge keeps the visible part as the box, as the
// generator boxes a person cut by the frame, or is dropped when most of them is outside. Mirrored
// half the time, with brightness and contrast jittered. With probability `upscale_small`, a
// person under 0.4 of the crop tall is enlarged twice, resized as a search at scale 2 does.
TrainingFrame training_crop(const TrainingFrame& frame, int crop, double upscale_small,
                            const std::optional<cv::Rect2d>& confuser, Rng& rng);

// The origins x0 along one axis at which a crop of `crop` pixels holds [lo, hi) whole, within
// [0, max_origin]: the interval [first, last] (a single origin, as near as it gets, when the
// span is longer than the crop). (pure)
struct OriginRange {
  int first = 0;
  int last = 0;
};
OriginRange origins_holding(double lo, double hi, int crop, int max_origin);

// A detector's confusers in a training frame: the detections scoring at least min_score whose
// IoU with every person is below max_iou, best first as given. (pure)
std::vector<cv::Rect2d> hard_negatives(const std::vector<Detection>& detections,
                                       const std::vector<cv::Rect2d>& people, double min_score,
                                       double max_iou);

// A hard negative: a confuser and the training frame it is in.
struct Confuser {
  std::size_t frame = 0;  // index into the frames mined
  cv::Rect2d box;         // frame pixels
  bool operator==(const Confuser&) const = default;
};

// Searches every frame with `detector` (detect: the whole frame, as at run time) and returns its
// hard negatives, in frame order. `progress` is called with the frames searched so far and the
// confusers found. A detector error names the frame's index.
Result<std::vector<Confuser>> mine_hard_negatives(
    const std::vector<TrainingFrame>& frames, PersonDetector& detector, double min_score,
    double max_iou,
    const std::function<void(std::size_t searched, std::size_t found)>& progress = {});

}  // namespace digfleet::perception::detector
