#pragma once
// Person detection behind one interface. Every backend passes the same contract test.

#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet::perception {

struct Detection {
  cv::Rect2d box;      // image pixels
  double score = 0.0;  // 0..1
};

class PersonDetector {
 public:
  PersonDetector() = default;
  PersonDetector(const PersonDetector&) = delete;
  PersonDetector& operator=(const PersonDetector&) = delete;
  virtual ~PersonDetector() = default;

  // People in a BGR frame, best first.
  virtual Result<std::vector<Detection>> detect(const cv::Mat& bgr) = 0;
  // People inside a region of the frame (image pixels), best first: the region is cut out and
  // searched alone, which is far cheaper than the whole frame once a tracker knows where to look.
  virtual Result<std::vector<Detection>> detect_in(const cv::Mat& bgr, const cv::Rect2d& region);
  virtual std::string name() const = 0;

 protected:
  // Cuts `region` out of the frame, searches the cut with `search` and moves the boxes found back
  // into frame pixels; a region under 8 px a side holds nobody. (detect_in's body, for overrides
  // that search a region their own way.)
  static Result<std::vector<Detection>> search_region(
      const cv::Mat& bgr, const cv::Rect2d& region,
      const std::function<Result<std::vector<Detection>>(const cv::Mat&)>& search);
};

// OpenCV's HOG people detector (Dalal-Triggs, 64x128 window). It needs people about 100 px tall:
// `upscale` enlarges the frame first for smaller ones (at a cost in time).
struct HogDetectorOptions {
  double upscale = 1.5;
  double hit_threshold = 0.0;
  double min_score = 0.2;
};
std::unique_ptr<PersonDetector> make_hog_detector(HogDetectorOptions options = {});

// A Darknet (.cfg + .weights) or ONNX detector loaded with OpenCV DNN, for example the
// yolo-fastest person detector. Far-away people are found on overlapping tiles enlarged to the
// network input as well as on the whole frame; boxes are merged by non-maximum suppression.
struct DnnDetectorOptions {
  std::filesystem::path model;   // .weights or .onnx
  std::filesystem::path config;  // .cfg for Darknet; empty for ONNX
  int input_size = 320;          // network input (pixels, square)
  int tiles_x = 3, tiles_y = 2;  // 0 disables tiling
  double overlap = 0.25;         // fraction of a tile shared with its neighbour
  double min_score = 0.3;        // objectness x class score
  double nms_iou = 0.45;
  int person_class = 0;
};
Result<std::unique_ptr<PersonDetector>> make_dnn_detector(const DnnDetectorOptions& options);

// Intersection over union of two boxes (pure).
double iou(const cv::Rect2d& a, const cv::Rect2d& b);

// Best first; ties broken by position and size, so the order never depends on arrival order.
void sort_detections(std::vector<Detection>& detections);

// Greedy non-maximum suppression: keeps the best of overlapping detections (pure).
std::vector<Detection> non_maximum_suppression(std::vector<Detection> detections,
                                               double iou_threshold);

// Non-maximum suppression that keeps the same detections, with the same scores, but gives each
// kept one the score-weighted mean of its own box and of the boxes it suppresses that overlap it at
// IoU of at least fuse_iou (corner by corner): several estimates of one person's extent, from the
// scales a frame is searched at, averaged instead of the best one alone (pure).
std::vector<Detection> non_maximum_fusion(std::vector<Detection> detections, double iou_threshold,
                                          double fuse_iou);

}  // namespace digfleet::perception
