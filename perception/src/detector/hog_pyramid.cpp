#include "detector/hog_pyramid.hpp"

#include <opencv2/imgproc.hpp>

namespace digfleet::perception::detector {

void scan_hog_pyramid(const cv::HOGDescriptor& hog, const cv::Mat& image, const HogScan& scan,
                      std::vector<cv::Rect>& found, std::vector<double>& margins) {
  std::vector<cv::Point> locations;
  std::vector<double> weights;
  cv::Mat level;
  double scale = 1.0;
  for (int i = 0; i < hog.nlevels; ++i) {
    const cv::Size size(cvRound(image.cols / scale), cvRound(image.rows / scale));
    if (size.width < hog.winSize.width || size.height < hog.winSize.height) break;
    if (size == image.size()) {
      level = image;
    } else {
      cv::resize(image, level, size, 0, 0, cv::INTER_LINEAR_EXACT);
    }
    hog.detect(level, locations, weights, scan.hit_threshold, scan.win_stride, scan.padding);
    const cv::Size window(cvRound(hog.winSize.width * scale), cvRound(hog.winSize.height * scale));
    for (std::size_t j = 0; j < locations.size(); ++j) {
      found.emplace_back(cvRound(locations[j].x * scale), cvRound(locations[j].y * scale),
                         window.width, window.height);
      margins.push_back(j < weights.size() ? weights[j] : 0.0);
    }
    if (scan.scale_step <= 1) break;
    scale *= scan.scale_step;
  }
}

}  // namespace digfleet::perception::detector
