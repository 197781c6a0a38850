#include "digfleet/perception/person_search.hpp"

#include <algorithm>

#include "digfleet/perception/motion_cue.hpp"

namespace digfleet::perception {

cv::Rect2d tracked_search_region(const cv::Rect2d& last) {
  const double w = std::max(96.0, 3.0 * last.width), h = std::max(96.0, 1.8 * last.height);
  return {last.x + last.width / 2 - w / 2, last.y + last.height / 2 - h / 2, w, h};
}

PersonSearch::PersonSearch(PersonDetector& detector, PersonSearchConfig config,
                           std::optional<cv::Rect2d> last_seen)
    : detector_(detector), config_(config), tracker_(config.tracker), last_(last_seen) {}

Result<std::vector<Detection>> PersonSearch::search(const cv::Mat& bgr, const cv::Mat& reference) {
  Result<std::vector<Detection>> detections = std::vector<Detection>{};
  searched_again_ = false;
  if (last_) {
    detections = detector_.detect_in(bgr, tracked_search_region(*last_));
    if (!detections) return detections.error();
    region_misses_ = detections->empty() ? region_misses_ + 1 : 0;
  }
  if (detections->empty() &&
      (!last_ || region_misses_ >= std::max(1, config_.region_misses_before_whole_frame))) {
    detections = detector_.detect(bgr);
    if (!detections) return detections.error();
    if (!detections->empty()) region_misses_ = 0;
    searched_again_ = config_.reacquire && last_.has_value();
    const AcquisitionConfig& acquisition = config_.acquisition;
    if (detections->size() > 1 && acquisition.motion_weight != 0 && !reference.empty()) {
      const std::vector<double> motion = box_motion(bgr, reference, *detections);
      detections = rank_by_motion(std::move(*detections), motion, acquisition.motion_weight,
                                  acquisition.full_motion_grey);
    }
  }
  return detections;
}

std::optional<cv::Rect2d> PersonSearch::follow(const std::vector<Detection>& detections,
                                               bool remembered) {
  if (remembered) region_misses_ = 0;
  const bool again = searched_again_ && !remembered;
  searched_again_ = false;
  const auto box = again ? tracker_.reacquire(detections) : tracker_.update(detections);
  if (box) last_ = box;
  return box;
}

Result<std::optional<cv::Rect2d>> PersonSearch::next(const cv::Mat& bgr, const cv::Mat& reference) {
  auto detections = search(bgr, reference);
  if (!detections) return detections.error();
  return follow(*detections);
}

}  // namespace digfleet::perception
