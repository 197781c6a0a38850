// The CNN person detector behind the PersonDetector interface.

#include "digfleet/perception/cnn_detector.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "detector/center_net.hpp"
#include "model/tagged_archive.hpp"

namespace digfleet::perception {
namespace {

// Smaller images hold no person the network can place (a 50 m person is about 20 px tall).
constexpr int kMinSide = 16;  // pixels

}  // namespace

double region_scale(cv::Size region, const std::vector<double>& scales) {
  const int side = std::max(region.width, region.height);
  double best = 0;
  for (double scale : scales) {
    if (side * scale <= kCnnRegionSide && scale > best) best = scale;
  }
  if (best > 0) return best;
  return scales.empty() ? 1.0 : *std::min_element(scales.begin(), scales.end());
}

namespace {

class CnnDetector final : public PersonDetector {
 public:
  CnnDetector(std::shared_ptr<detector::LoadedModel> model, CnnDetectorOptions options)
      : model_(std::move(model)), options_(options) {}

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    return detect_at_scales(bgr, options_.scales);
  }

  // A region cut around a tracked person needs one scale, the largest at which the region fits
  // the network's training crop: the person (a fraction of the region) is then at a size the
  // network was trained on, and the search costs a fraction of three scales.
  Result<std::vector<Detection>> detect_in(const cv::Mat& bgr, const cv::Rect2d& region) override {
    return search_region(bgr, region, [this](const cv::Mat& cut) {
      const auto& scales =
          options_.region_scales.empty() ? options_.scales : options_.region_scales;
      return detect_at_scales(cut, {region_scale(cut.size(), scales)});
    });
  }

  std::string name() const override { return "cnn"; }

 private:
  std::shared_ptr<detector::LoadedModel>
      model_;  // shared by the detectors of one file: eval mode, no state changes in forward
  CnnDetectorOptions options_;

  // The network's output (5, h, w) for one image, averaged with its mirror image's if asked.
  torch::Tensor search(const cv::Mat& image) const {
    const auto input = detector::frame_to_input(image);
    if (!options_.mirror) return model_->net->forward(input)[0];
    const auto both = model_->net->forward(torch::cat({input, input.flip({3})}));
    return 0.5 * (both[0] + detector::unmirror_output(both[1]));
  }

  Result<std::vector<Detection>> detect_at_scales(const cv::Mat& bgr,
                                                  const std::vector<double>& scales) const {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"cnn: expected a BGR frame"};
    if (bgr.rows < kMinSide || bgr.cols < kMinSide) return std::vector<Detection>{};
    try {
      c10::InferenceMode inference;
      std::vector<Detection> found;
      cv::Mat scaled;
      for (double scale : scales) {
        const cv::Mat* image = &bgr;
        if (scale != 1.0) {
          if (bgr.rows * scale < kMinSide || bgr.cols * scale < kMinSide) continue;
          cv::resize(bgr, scaled, {}, scale, scale, cv::INTER_AREA);
          image = &scaled;
        }
        const auto output = search(*image);
        for (Detection d : detector::decode(output, image->cols, image->rows, options_)) {
          d.box = cv::Rect2d(d.box.x / scale, d.box.y / scale, d.box.width / scale,
                             d.box.height / scale) &
                  cv::Rect2d(0, 0, bgr.cols, bgr.rows);
          found.push_back(d);
        }
      }
      found =
          options_.scale_fusion_iou > 0
              ? non_maximum_fusion(std::move(found), options_.nms_iou, options_.scale_fusion_iou)
              : non_maximum_suppression(std::move(found), options_.nms_iou);
      if (static_cast<int>(found.size()) > options_.max_detections) {
        found.resize(static_cast<std::size_t>(options_.max_detections));
      }
      return found;
    } catch (const std::exception& e) {
      return Error{"cnn: " + model::first_line(e.what())};
    }
  }
};

}  // namespace

Result<std::unique_ptr<PersonDetector>> make_cnn_detector(const std::filesystem::path& model_file,
                                                          CnnDetectorOptions options) {
  auto factory = load_cnn_detector(model_file, options);
  if (!factory) return factory.error();
  return (*factory)();
}

Result<DetectorFactory> load_cnn_detector(const std::filesystem::path& model_file,
                                          CnnDetectorOptions options) {
  auto model = detector::load_model(model_file);
  if (!model) return model.error();
  auto shared = std::make_shared<detector::LoadedModel>(std::move(model).value());
  return DetectorFactory([shared, options]() -> std::unique_ptr<PersonDetector> {
    return std::make_unique<CnnDetector>(shared, options);
  });
}

}  // namespace digfleet::perception
