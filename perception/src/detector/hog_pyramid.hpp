#pragma once
// HOGDescriptor::detectMultiScale's image pyramid, scanned one level after the other (private).
// OpenCV's own parallel scan appends a level's windows and their margins under two separate
// locks, so under load another level's windows can slip in between and the margins no longer
// belong to their windows (seen as two range detectors giving 3 and 5 boxes on one frame). The
// same levels and rounding as OpenCV's, without grouping.

#include <opencv2/objdetect.hpp>
#include <vector>

namespace digfleet::perception::detector {

struct HogScan {
  double hit_threshold = 0;  // SVM margin a window needs
  cv::Size win_stride{8, 8};
  cv::Size padding{0, 0};
  double scale_step = 1.05;  // between pyramid levels; <= 1 scans one level
};

// Appends every window over the threshold (image pixels) and its SVM margin.
void scan_hog_pyramid(const cv::HOGDescriptor& hog, const cv::Mat& image, const HogScan& scan,
                      std::vector<cv::Rect>& found, std::vector<double>& margins);

}  // namespace digfleet::perception::detector
