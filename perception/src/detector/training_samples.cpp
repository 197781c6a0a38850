// The CNN person detector's training crops and hard negatives.

#include "detector/training_samples.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace digfleet::perception::detector {

OriginRange origins_holding(double lo, double hi, int crop, int max_origin) {
  const int first = std::clamp(static_cast<int>(std::ceil(hi)) - crop, 0, max_origin);
  const int last = std::clamp(static_cast<int>(std::floor(lo)), first, max_origin);
  return {first, last};
}

TrainingFrame training_crop(const TrainingFrame& frame, int crop, double upscale_small,
                            const std::optional<cv::Rect2d>& confuser, Rng& rng) {
  cv::Mat image = frame.bgr;
  std::vector<cv::Rect2d> people = frame.people;
  double scale = std::exp(rng.uniform(-0.1, 0.1));
  if (!people.empty()) scale = std::min(scale, 0.8 * crop / people.front().height);
  bool upscaled = false;
  if (upscale_small > 0 && !people.empty() && people.front().height < 0.4 * crop &&
      rng.bernoulli(upscale_small)) {
    scale *= 2;
    upscaled = true;
  }
  const auto scaled = [scale](const cv::Rect2d& b) {
    return cv::Rect2d(b.x * scale, b.y * scale, b.width * scale, b.height * scale);
  };
  if (std::abs(scale - 1) > 1e-3) {
    cv::resize(frame.bgr, image, {}, scale, scale,
               scale < 1 || upscaled ? cv::INTER_AREA : cv::INTER_LINEAR);
    for (auto& b : people) b = scaled(b);
  }
  if (image.cols < crop || image.rows < crop) {
    cv::copyMakeBorder(image, image, 0, std::max(0, crop - image.rows), 0,
                       std::max(0, crop - image.cols), cv::BORDER_REPLICATE);
  }
  const int max_x = image.cols - crop, max_y = image.rows - crop;
  int x0 = rng.uniform_int(0, max_x), y0 = rng.uniform_int(0, max_y);
  std::optional<cv::Rect2d> hold;
  if (confuser) {
    hold = scaled(*confuser);
  } else if (!people.empty() && rng.bernoulli(0.75)) {
    hold = people.front();
  }
  if (hold) {
    const OriginRange xs = origins_holding(hold->x, hold->x + hold->width, crop, max_x);
    const OriginRange ys = origins_holding(hold->y, hold->y + hold->height, crop, max_y);
    x0 = rng.uniform_int(xs.first, xs.last);
    y0 = rng.uniform_int(ys.first, ys.last);
  }
  TrainingFrame out;
  const double contrast = rng.uniform(0.75, 1.25), brightness = rng.uniform(-25.0, 25.0);
  image(cv::Rect(x0, y0, crop, crop))
      .convertTo(out.bgr, CV_8UC3, contrast, brightness + 127.5 * (1 - contrast));
  const cv::Rect2d window(x0, y0, crop, crop);
  for (const auto& b : people) {
    const cv::Rect2d visible = b & window;
    if (visible.area() < 0.5 * b.area()) continue;  // mostly outside: not this crop's person
    out.people.push_back(visible - cv::Point2d(x0, y0));
  }
  if (rng.bernoulli(0.5)) {
    cv::flip(out.bgr, out.bgr, 1);
    for (auto& b : out.people) b.x = crop - b.x - b.width;
  }
  return out;
}

std::vector<cv::Rect2d> hard_negatives(const std::vector<Detection>& detections,
                                       const std::vector<cv::Rect2d>& people, double min_score,
                                       double max_iou) {
  std::vector<cv::Rect2d> confusers;
  for (const Detection& d : detections) {
    if (d.score < min_score) continue;
    const bool on_a_person = std::any_of(people.begin(), people.end(), [&](const cv::Rect2d& p) {
      return iou(d.box, p) >= max_iou;
    });
    if (!on_a_person) confusers.push_back(d.box);
  }
  return confusers;
}

Result<std::vector<Confuser>> mine_hard_negatives(
    const std::vector<TrainingFrame>& frames, PersonDetector& detector, double min_score,
    double max_iou, const std::function<void(std::size_t searched, std::size_t found)>& progress) {
  std::vector<Confuser> pool;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    auto found = detector.detect(frames[i].bgr);
    if (!found) {
      return Error{"hard negatives, training frame " + std::to_string(i) + ": " +
                   found.error().message};
    }
    for (const cv::Rect2d& box : hard_negatives(*found, frames[i].people, min_score, max_iou)) {
      pool.push_back({i, box});
    }
    if (progress) progress(i + 1, pool.size());
  }
  return pool;
}

}  // namespace digfleet::perception::detector
