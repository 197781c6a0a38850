#include "digfleet/perception/camera_motion.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "digfleet/perception/tracker.hpp"

namespace digfleet::perception {

cv::Mat camera_motion_image(const cv::Mat& bgr, const CameraMotionConfig& config) {
  cv::Mat grey, small, image;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = bgr;
  }
  const double scale = std::clamp(config.scale, 0.05, 1.0);
  if (scale < 1.0) {
    cv::resize(grey, small, {}, scale, scale, cv::INTER_AREA);
  } else {
    small = grey;
  }
  small.convertTo(image, CV_32F, 1.0 / 255.0);
  return image;
}

namespace {

// The weighted normalized cross-correlation of `from` with `to` sampled at x + shift: about 1
// for two frames of one scene so aligned, whatever the light did between them, about 0 for a
// cut.
double aligned_correlation(const cv::Mat& from, const cv::Mat& to, cv::Point2d shift,
                           const cv::Mat& weight) {
  cv::Mat warped;
  const cv::Matx23d sample_at(1, 0, shift.x, 0, 1, shift.y);  // warped(x) = to(x + shift)
  cv::warpAffine(to, warped, sample_at, to.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  const double total = cv::sum(weight)[0];
  const cv::Mat a = from - from.dot(weight) / total, b = warped - warped.dot(weight) / total;
  const cv::Mat weighted_a = a.mul(weight);
  const double spreads = std::sqrt(weighted_a.dot(a) * b.mul(weight).dot(b));
  return spreads > 0 ? weighted_a.dot(b) / spreads : 0.0;
}

// The shift of one image to the other (measurement pixels), or nothing when it is not trusted.
std::optional<cv::Point2d> region_shift(const cv::Mat& from, const cv::Mat& to,
                                        const CameraMotionConfig& config, double limit) {
  // An image without texture (a spread under a thousandth of the grey range) has nothing to
  // align.
  for (const cv::Mat* image : {&from, &to}) {
    cv::Scalar mean, spread;
    cv::meanStdDev(*image, mean, spread);
    if (spread[0] < 1e-3) return std::nullopt;
  }
  // A Hann window keeps the frame's edges (a replicated border, a cut) from dominating.
  thread_local cv::Mat hann;
  if (hann.size() != from.size()) cv::createHanningWindow(hann, from.size(), CV_32F);
  double response = 0;
  const cv::Point2d shift = cv::phaseCorrelate(from, to, hann, &response);
  if (!(response >= config.min_response)) return std::nullopt;
  if (!std::isfinite(shift.x) || !std::isfinite(shift.y) || std::hypot(shift.x, shift.y) > limit)
    return std::nullopt;
  if (!(aligned_correlation(from, to, shift, hann) >= config.min_correlation)) return std::nullopt;
  return shift;
}

}  // namespace

cv::Point2d scene_shift(const cv::Mat& from_image, const cv::Mat& to_image,
                        const CameraMotionConfig& config) {
  if (from_image.empty() || from_image.size() != to_image.size() || from_image.cols < 8 ||
      from_image.rows < 8)
    return {0, 0};
  const double scale = std::clamp(config.scale, 0.05, 1.0);
  const double limit = config.max_shift_fraction * from_image.cols;  // measurement pixels
  const auto shift = region_shift(from_image, to_image, config, limit);
  if (!shift) return {0, 0};
  return {shift->x / scale, shift->y / scale};
}

std::vector<cv::Point2d> chain_shifts(std::span<const cv::Point2d> shifts) {
  std::vector<cv::Point2d> offsets(shifts.size(), cv::Point2d(0, 0));
  for (std::size_t k = 1; k < shifts.size(); ++k) offsets[k] = offsets[k - 1] + shifts[k];
  return offsets;
}

std::vector<cv::Point2d> scene_shifts(const std::vector<cv::Mat>& frames,
                                      const CameraMotionConfig& config) {
  std::vector<cv::Point2d> shifts(frames.size(), cv::Point2d(0, 0));
  cv::Mat previous;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    cv::Mat image = camera_motion_image(frames[k], config);
    if (k > 0) shifts[k] = scene_shift(previous, image, config);
    previous = std::move(image);
  }
  return shifts;
}

std::vector<cv::Point2d> window_offsets(std::span<const cv::Point2d> shifts,
                                        const CameraMotionConfig& config) {
  double squares = 0;
  for (std::size_t k = 1; k < shifts.size(); ++k)
    squares += shifts[k].x * shifts[k].x + shifts[k].y * shifts[k].y;
  const double rms = shifts.size() > 1 ? std::sqrt(squares / double(shifts.size() - 1)) : 0.0;
  cv::Point2d net(0, 0);
  double path = 0;
  for (std::size_t k = 1; k < shifts.size(); ++k) {
    net += shifts[k];
    path += std::hypot(shifts[k].x, shifts[k].y);
  }
  const bool shaking =
      rms >= config.min_shake_px && std::hypot(net.x, net.y) <= config.max_drift_ratio * path;
  if (!shaking) return std::vector<cv::Point2d>(shifts.size(), {0, 0});
  return chain_shifts(shifts);
}

std::vector<cv::Point2d> camera_offsets(const std::vector<cv::Mat>& window,
                                        const CameraMotionConfig& config) {
  return window_offsets(scene_shifts(window, config), config);
}

std::vector<std::optional<cv::Rect2d>> shift_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes, std::span<const cv::Point2d> offsets,
    double sign) {
  std::vector<std::optional<cv::Rect2d>> shifted = boxes;
  for (std::size_t k = 0; k < shifted.size() && k < offsets.size(); ++k) {
    if (!shifted[k]) continue;
    shifted[k]->x += sign * offsets[k].x;
    shifted[k]->y += sign * offsets[k].y;
  }
  return shifted;
}

std::vector<std::optional<cv::Rect2d>> steady_boxes_in_scene(
    const std::vector<std::optional<cv::Rect2d>>& boxes, std::span<const cv::Point2d> offsets) {
  if (offsets.empty()) return steady_boxes(boxes);
  return shift_boxes(steady_boxes(shift_boxes(boxes, offsets, -1.0)), offsets, +1.0);
}

}  // namespace digfleet::perception
