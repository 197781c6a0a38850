#include "digfleet/perception/motion_cue.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <opencv2/imgproc.hpp>

namespace digfleet::perception {

std::vector<double> box_motion(const cv::Mat& bgr, const cv::Mat& reference_bgr,
                               const std::vector<Detection>& detections) {
  std::vector<double> motion(detections.size(), 0.0);
  if (detections.empty() || bgr.empty() || bgr.size() != reference_bgr.size()) return motion;
  cv::Mat grey, reference_grey, difference;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(reference_bgr, reference_grey, cv::COLOR_BGR2GRAY);
  cv::absdiff(grey, reference_grey, difference);
  // The frame's median difference, from its histogram.
  std::array<long, 256> histogram{};
  for (int y = 0; y < difference.rows; ++y) {
    const auto* row = difference.ptr<std::uint8_t>(y);
    for (int x = 0; x < difference.cols; ++x) ++histogram[row[x]];
  }
  const long half = static_cast<long>(difference.total()) / 2;
  long seen = 0;
  int median = 0;
  while (median < 255 && seen + histogram[static_cast<std::size_t>(median)] <= half)
    seen += histogram[static_cast<std::size_t>(median++)];
  const cv::Rect frame(0, 0, difference.cols, difference.rows);
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const cv::Rect2d& b = detections[i].box;
    const cv::Rect box = cv::Rect(cvFloor(b.x), cvFloor(b.y), cvCeil(b.x + b.width) - cvFloor(b.x),
                                  cvCeil(b.y + b.height) - cvFloor(b.y)) &
                         frame;
    if (box.area() == 0) continue;
    motion[i] = std::max(0.0, cv::mean(difference(box))[0] - median);
  }
  return motion;
}

std::optional<int> motion_reference_index(int index, int gap_frames, int count) {
  if (index + gap_frames < count) return index + gap_frames;
  if (index >= gap_frames) return index - gap_frames;
  return std::nullopt;
}

cv::Mat motion_reference(const std::vector<cv::Mat>& frames, int index, int gap_frames) {
  const auto reference = motion_reference_index(index, gap_frames, static_cast<int>(frames.size()));
  return reference ? frames[static_cast<std::size_t>(*reference)] : cv::Mat();
}

std::vector<Detection> rank_by_motion(std::vector<Detection> detections,
                                      const std::vector<double>& motion, double weight,
                                      double full_motion_grey) {
  if (detections.size() != motion.size() || weight == 0 || full_motion_grey <= 0) return detections;
  // Boxes that mostly overlap are taken for one person (a part and the whole, the arm and the
  // body): they share the most motion among them, so the score still picks the box within them.
  const auto same_person = [](const cv::Rect2d& a, const cv::Rect2d& b) {
    const double smaller = std::min(a.area(), b.area());
    return smaller > 0 && (a & b).area() >= 0.5 * smaller;
  };
  std::vector<double> key(detections.size());
  for (std::size_t i = 0; i < detections.size(); ++i) {
    double shared = motion[i];
    for (std::size_t j = 0; j < detections.size(); ++j)
      if (same_person(detections[i].box, detections[j].box)) shared = std::max(shared, motion[j]);
    key[i] = detections[i].score + weight * std::min(1.0, shared / full_motion_grey);
  }
  std::vector<std::size_t> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] > key[b]; });
  std::vector<Detection> ranked;
  ranked.reserve(detections.size());
  for (const std::size_t i : order) ranked.push_back(detections[i]);
  return ranked;
}

}  // namespace digfleet::perception
