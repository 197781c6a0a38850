#include "digfleet/perception/person_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <tuple>

#include "detector/hog_pyramid.hpp"

namespace digfleet::perception {

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

void sort_detections(std::vector<Detection>& detections) {
  std::sort(detections.begin(), detections.end(), [](const Detection& a, const Detection& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.box.y != b.box.y) return a.box.y < b.box.y;
    if (a.box.x != b.box.x) return a.box.x < b.box.x;
    if (a.box.height != b.box.height) return a.box.height < b.box.height;
    return a.box.width < b.box.width;
  });
}

std::vector<Detection> non_maximum_suppression(std::vector<Detection> detections,
                                               double iou_threshold) {
  // No two boxes overlap at IoU 2: nothing is fused, and each kept box is its own.
  return non_maximum_fusion(std::move(detections), iou_threshold, 2.0);
}

std::vector<Detection> non_maximum_fusion(std::vector<Detection> detections, double iou_threshold,
                                          double fuse_iou) {
  sort_detections(detections);
  struct Cluster {
    Detection best;
    int members = 0;
    double weight = 0;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // score-weighted sums of the corners
    void add(const cv::Rect2d& box, double w) {
      ++members;
      weight += w;
      x0 += w * box.x, y0 += w * box.y;
      x1 += w * box.br().x, y1 += w * box.br().y;
    }
  };
  std::vector<Cluster> clusters;
  for (const auto& d : detections) {
    Cluster* owner = nullptr;
    double owner_iou = 0;
    for (auto& c : clusters) {
      const double overlap = iou(d.box, c.best.box);
      if (overlap > iou_threshold) {
        owner = &c, owner_iou = overlap;
        break;
      }
    }
    if (owner == nullptr) {
      clusters.push_back({d});
      clusters.back().add(d.box, std::max(d.score, 1e-9));
    } else if (owner_iou >= fuse_iou) {
      owner->add(d.box, std::max(d.score, 1e-9));
    }
  }
  std::vector<Detection> kept;
  kept.reserve(clusters.size());
  for (const auto& c : clusters) {
    Detection fused = c.best;
    if (c.members > 1)
      fused.box = cv::Rect2d(cv::Point2d(c.x0 / c.weight, c.y0 / c.weight),
                             cv::Point2d(c.x1 / c.weight, c.y1 / c.weight));
    kept.push_back(fused);
  }
  return kept;
}

Result<std::vector<Detection>> PersonDetector::search_region(
    const cv::Mat& bgr, const cv::Rect2d& region,
    const std::function<Result<std::vector<Detection>>(const cv::Mat&)>& search) {
  const cv::Rect r = cv::Rect(region & cv::Rect2d(0, 0, bgr.cols, bgr.rows));
  if (r.width < 8 || r.height < 8) return std::vector<Detection>{};
  auto found = search(bgr(r).clone());
  if (!found) return found;
  for (auto& d : *found) d.box += cv::Point2d(r.x, r.y);
  return found;
}

Result<std::vector<Detection>> PersonDetector::detect_in(const cv::Mat& bgr,
                                                         const cv::Rect2d& region) {
  return search_region(bgr, region, [this](const cv::Mat& cut) { return detect(cut); });
}

namespace {

class HogDetector final : public PersonDetector {
 public:
  explicit HogDetector(HogDetectorOptions options) : options_(options) {
    hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  }
  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"hog: expected a BGR frame"};
    cv::Mat image;
    if (options_.upscale != 1.0) {
      cv::resize(bgr, image, {}, options_.upscale, options_.upscale, cv::INTER_LINEAR);
    } else {
      image = bgr;
    }
    // OpenCV's HOG scan reads past an image smaller than its window: nobody fits in one.
    if (image.cols < hog_.winSize.width || image.rows < hog_.winSize.height) {
      return std::vector<Detection>{};
    }
    std::vector<cv::Rect> found;
    std::vector<double> weights;
    // Raw windows, level by level (OpenCV's parallel scan can pair windows with other windows'
    // margins), sorted into one canonical order before grouping.
    detector::scan_hog_pyramid(hog_, image, {options_.hit_threshold, {8, 8}, {16, 16}, 1.05}, found,
                               weights);
    {
      std::vector<std::size_t> order(found.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const cv::Rect& ra = found[a];
        const cv::Rect& rb = found[b];
        return std::tie(ra.y, ra.x, ra.height, ra.width, weights[a]) <
               std::tie(rb.y, rb.x, rb.height, rb.width, weights[b]);
      });
      std::vector<cv::Rect> sorted;
      std::vector<double> sorted_weights;
      for (std::size_t k : order) sorted.push_back(found[k]), sorted_weights.push_back(weights[k]);
      found = sorted;
      weights = sorted_weights;
      hog_.groupRectangles(found, weights, 2, 0.2);
    }
    std::vector<Detection> out;
    for (std::size_t i = 0; i < found.size(); ++i) {
      // The 64x128 window holds the person in its middle ~ 3/4 of the height: tighten the box.
      cv::Rect2d r(found[i].x / options_.upscale, found[i].y / options_.upscale,
                   found[i].width / options_.upscale, found[i].height / options_.upscale);
      r = cv::Rect2d(r.x + 0.18 * r.width, r.y + 0.09 * r.height, 0.64 * r.width, 0.82 * r.height);
      const double score = 1.0 / (1.0 + std::exp(-(i < weights.size() ? weights[i] : 0.0)));
      if (score >= options_.min_score) out.push_back({r, score});
    }
    return non_maximum_suppression(std::move(out), 0.4);
  }
  std::string name() const override { return "hog"; }

 private:
  HogDetectorOptions options_;
  cv::HOGDescriptor hog_;
};

class DnnDetector final : public PersonDetector {
 public:
  DnnDetector(cv::dnn::Net net, DnnDetectorOptions options)
      : net_(std::move(net)), options_(std::move(options)) {
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    outputs_ = net_.getUnconnectedOutLayersNames();
  }

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"dnn: expected a BGR frame"};
    std::vector<Detection> all;
    std::vector<cv::Rect> regions = {cv::Rect(0, 0, bgr.cols, bgr.rows)};
    if (options_.tiles_x > 0 && options_.tiles_y > 0) {
      const double tw = bgr.cols / (options_.tiles_x - (options_.tiles_x - 1) * options_.overlap);
      const double th = bgr.rows / (options_.tiles_y - (options_.tiles_y - 1) * options_.overlap);
      for (int ty = 0; ty < options_.tiles_y; ++ty) {
        for (int tx = 0; tx < options_.tiles_x; ++tx) {
          const int x = static_cast<int>(std::round(tx * tw * (1 - options_.overlap)));
          const int y = static_cast<int>(std::round(ty * th * (1 - options_.overlap)));
          regions.emplace_back(x, y, std::min(static_cast<int>(std::round(tw)), bgr.cols - x),
                               std::min(static_cast<int>(std::round(th)), bgr.rows - y));
        }
      }
    }
    for (const cv::Rect& region : regions) {
      // A tile of a tiny image can round to nothing (or to one pixel, which would be resized
      // into a degenerate line): skip it.
      if (region.width < 2 || region.height < 2) continue;
      // Keep the aspect ratio: letterbox the region into the square input.
      const cv::Mat tile = bgr(region);
      const double scale =
          static_cast<double>(options_.input_size) / std::max(tile.cols, tile.rows);
      cv::Mat resized,
          input(options_.input_size, options_.input_size, CV_8UC3, cv::Scalar(127, 127, 127));
      cv::resize(tile, resized, {}, scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      resized.copyTo(input(cv::Rect(0, 0, resized.cols, resized.rows)));
      const cv::Mat blob = cv::dnn::blobFromImage(
          input, 1 / 255.0, {options_.input_size, options_.input_size}, {}, true, false);
      net_.setInput(blob);
      std::vector<cv::Mat> outs;
      net_.forward(outs, outputs_);
      for (const cv::Mat& out : outs) {
        for (int row = 0; row < out.rows; ++row) {
          const float* v = out.ptr<float>(row);
          if (out.cols < 5 + options_.person_class + 1) continue;
          const double score = v[4] * v[5 + options_.person_class];
          if (score < options_.min_score) continue;
          const double cx = v[0] * options_.input_size / scale,
                       cy = v[1] * options_.input_size / scale;
          const double w = v[2] * options_.input_size / scale,
                       h = v[3] * options_.input_size / scale;
          cv::Rect2d box(region.x + cx - w / 2, region.y + cy - h / 2, w, h);
          box &= cv::Rect2d(0, 0, bgr.cols, bgr.rows);
          if (box.area() > 0) all.push_back({box, score});
        }
      }
    }
    return non_maximum_suppression(std::move(all), options_.nms_iou);
  }
  std::string name() const override { return "dnn"; }

 private:
  cv::dnn::Net net_;
  DnnDetectorOptions options_;
  std::vector<std::string> outputs_;
};

}  // namespace

std::unique_ptr<PersonDetector> make_hog_detector(HogDetectorOptions options) {
  return std::make_unique<HogDetector>(options);
}

Result<std::unique_ptr<PersonDetector>> make_dnn_detector(const DnnDetectorOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.model, ec))
    return Error{options.model.string() + ": detector model file not found"};
  const bool darknet = options.model.extension() == ".weights";
  if (darknet && !std::filesystem::is_regular_file(options.config, ec)) {
    return Error{options.config.string() + ": Darknet .cfg file not found"};
  }
  if (options.input_size < 32 || options.input_size % 32 != 0)
    return Error{"dnn: input_size must be a multiple of 32"};
  try {
    cv::dnn::Net net =
        darknet ? cv::dnn::readNetFromDarknet(options.config.string(), options.model.string())
                : cv::dnn::readNet(options.model.string());
    if (net.empty()) return Error{options.model.string() + ": cannot load the detector"};
    return std::unique_ptr<PersonDetector>(std::make_unique<DnnDetector>(std::move(net), options));
  } catch (const cv::Exception& e) {
    return Error{options.model.string() + ": cannot load the detector: " + e.msg};
  }
}

}  // namespace digfleet::perception
