#include "digfleet/perception/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace digfleet::perception {

PersonTracker::PersonTracker(TrackerConfig config) : config_(config) {}

std::optional<cv::Rect2d> PersonTracker::start(const Detection& best) {
  box_ = best.box;
  velocity_ = {0, 0};
  missed_ = 0;
  return box_;
}

cv::Rect2d PersonTracker::prediction() const {
  return {box_->x + velocity_.x, box_->y + velocity_.y, box_->width, box_->height};
}

const Detection* PersonTracker::associate(const cv::Rect2d& predicted,
                                          const std::vector<Detection>& detections) const {
  const Detection* match = nullptr;
  double best = -1;
  const cv::Point2d centre(predicted.x + predicted.width / 2, predicted.y + predicted.height / 2);
  for (const auto& d : detections) {
    const cv::Point2d c(d.box.x + d.box.width / 2, d.box.y + d.box.height / 2);
    const double overlap = iou(predicted, d.box);
    const double near = std::hypot(c.x - centre.x, c.y - centre.y) < predicted.height ? 0.05 : 0.0;
    const double affinity = std::max(overlap, near) * (0.5 + 0.5 * d.score);
    if ((overlap >= config_.min_iou || near > 0) && affinity > best) best = affinity, match = &d;
  }
  return match;
}

std::optional<cv::Rect2d> PersonTracker::follow(const cv::Rect2d& predicted,
                                                const Detection& match) {
  const double a = config_.smoothing;
  const cv::Rect2d smoothed(a * match.box.x + (1 - a) * predicted.x,
                            a * match.box.y + (1 - a) * predicted.y,
                            a * match.box.width + (1 - a) * predicted.width,
                            a * match.box.height + (1 - a) * predicted.height);
  velocity_ = 0.5 * velocity_ + 0.5 * cv::Point2d(smoothed.x - box_->x, smoothed.y - box_->y);
  box_ = smoothed;
  missed_ = 0;
  return box_;
}

std::optional<cv::Rect2d> PersonTracker::update(const std::vector<Detection>& detections) {
  if (!box_) {
    if (detections.empty()) return std::nullopt;
    return start(detections.front());  // start on the best detection
  }
  const cv::Rect2d predicted = prediction();
  if (const Detection* match = associate(predicted, detections)) return follow(predicted, *match);
  if (++missed_ > config_.max_missed_frames) {
    box_.reset();
    return std::nullopt;
  }
  box_ = predicted;  // bridge the miss
  return box_;
}

std::optional<cv::Rect2d> PersonTracker::reacquire(const std::vector<Detection>& detections) {
  if (!box_ || detections.empty()) return update(detections);
  const cv::Rect2d predicted = prediction();
  if (const Detection* match = associate(predicted, detections)) return follow(predicted, *match);
  return start(detections.front());
}

std::vector<std::optional<cv::Rect2d>> track_boxes(
    const std::vector<std::vector<Detection>>& per_frame, TrackerConfig config) {
  PersonTracker tracker(config);
  std::vector<std::optional<cv::Rect2d>> out;
  out.reserve(per_frame.size());
  for (const auto& detections : per_frame) out.push_back(tracker.update(detections));
  return out;
}

namespace {

double median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<long>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}

}  // namespace

std::vector<std::optional<cv::Rect2d>> steady_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes) {
  std::vector<double> t, cx, cy, w, h;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i]) continue;
    t.push_back(static_cast<double>(i));
    cx.push_back(boxes[i]->x + boxes[i]->width / 2);
    cy.push_back(boxes[i]->y + boxes[i]->height / 2);
    w.push_back(boxes[i]->width);
    h.push_back(boxes[i]->height);
  }
  if (t.size() < 2) return boxes;
  const double n = static_cast<double>(t.size());
  double mt = 0, mx = 0, my = 0;
  for (std::size_t k = 0; k < t.size(); ++k) mt += t[k] / n, mx += cx[k] / n, my += cy[k] / n;
  double stt = 0, stx = 0, sty = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    stt += (t[k] - mt) * (t[k] - mt);
    stx += (t[k] - mt) * (cx[k] - mx);
    sty += (t[k] - mt) * (cy[k] - my);
  }
  const double vx = stx / stt, vy = sty / stt;  // pixels per frame
  const double width = median(w), height = median(h);
  std::vector<std::optional<cv::Rect2d>> out(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i]) continue;
    const double dt = static_cast<double>(i) - mt;
    out[i] = cv::Rect2d(mx + vx * dt - width / 2, my + vy * dt - height / 2, width, height);
  }
  return out;
}

}  // namespace digfleet::perception
