#pragma once
// A test double for the person detector: it sees one person in the middle of whatever it
// searches while `sees` is true (nobody otherwise; nor in the region searches listed as missed),
// and counts whole-frame and region searches.

#include <algorithm>
#include <string>
#include <vector>

#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception::testing_support {

class CountingCentreDetector final : public PersonDetector {
 public:
  explicit CountingCentreDetector(bool sees_someone = true) : sees(sees_someone) {}
  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    ++whole_frame_searches;
    return centre_of(cv::Rect2d(0, 0, bgr.cols, bgr.rows));
  }
  Result<std::vector<Detection>> detect_in(const cv::Mat&, const cv::Rect2d& region) override {
    ++region_searches;
    if (std::find(missed_region_searches.begin(), missed_region_searches.end(), region_searches) !=
        missed_region_searches.end())
      return std::vector<Detection>{};
    return centre_of(region);
  }
  std::string name() const override { return "counting-centre"; }

  bool sees;
  std::vector<int> missed_region_searches;  // these region searches (from 1) find nobody
  int whole_frame_searches = 0;
  int region_searches = 0;

 private:
  std::vector<Detection> centre_of(const cv::Rect2d& r) const {
    if (!sees) return {};
    return {{cv::Rect2d(r.x + r.width * 0.4, r.y + r.height * 0.2, r.width * 0.2, r.height * 0.6),
             0.9}};
  }
};

}  // namespace digfleet::perception::testing_support
