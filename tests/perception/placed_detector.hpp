#pragma once
// A test double for the person detector: people placed frame by frame. Frame k is a Mat whose
// first pixel's blue value holds k (numbered_frames), and a search finds the people of that
// frame whose centre lies in what it searches, best score first. Counts the searches.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception::testing_support {

class PlacedDetector final : public PersonDetector {
 public:
  struct Person {
    std::vector<cv::Rect2d> boxes;  // by frame
    std::vector<double> scores;     // by frame
  };
  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    ++whole_frame_searches;
    return found(bgr, cv::Rect2d(0, 0, bgr.cols, bgr.rows));
  }
  Result<std::vector<Detection>> detect_in(const cv::Mat& bgr, const cv::Rect2d& region) override {
    ++region_searches;
    return found(bgr, region);
  }
  std::string name() const override { return "placed"; }

  std::vector<Person> people;
  int whole_frame_searches = 0, region_searches = 0;

 private:
  std::vector<Detection> found(const cv::Mat& bgr, const cv::Rect2d& region) const {
    const auto frame = static_cast<std::size_t>(bgr.at<cv::Vec3b>(0, 0)[0]);
    std::vector<Detection> out;
    for (const Person& p : people) {
      if (frame >= p.boxes.size() || p.scores[frame] <= 0) continue;
      const cv::Rect2d& b = p.boxes[frame];
      if (region.contains(cv::Point2d(b.x + b.width / 2, b.y + b.height / 2)))
        out.push_back({b, p.scores[frame]});
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    return out;
  }
};

// `count` black 640 x 480 frames numbered for PlacedDetector.
inline std::vector<cv::Mat> numbered_frames(int count) {
  std::vector<cv::Mat> frames;
  for (int k = 0; k < count; ++k) {
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    frame.at<cv::Vec3b>(0, 0)[0] = static_cast<std::uint8_t>(k);
    frames.push_back(frame);
  }
  return frames;
}

}  // namespace digfleet::perception::testing_support
