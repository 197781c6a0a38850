// The CNN person detector behind the PersonDetector interface.

#include "digfleet/perception/cnn_detector.hpp"

#include <opencv2/imgproc.hpp>

#include "detector/center_net.hpp"
#include "model/tagged_archive.hpp"

namespace digfleet::perception {
namespace {

// Smaller images hold no person the network can place (a 50 m person is about 20 px tall).
constexpr int kMinSide = 16;  // pixels

class CnnDetector final : public PersonDetector {
 public:
  CnnDetector(std::shared_ptr<detector::LoadedModel> model, CnnDetectorOptions options)
      : model_(std::move(model)), options_(options) {}

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"cnn: expected a BGR frame"};
    if (bgr.rows < kMinSide || bgr.cols < kMinSide) return std::vector<Detection>{};
    try {
      c10::InferenceMode inference;
      std::vector<Detection> found;
      cv::Mat scaled;
      for (double scale : options_.scales) {
        const cv::Mat* image = &bgr;
        if (scale != 1.0) {
          if (bgr.rows * scale < kMinSide || bgr.cols * scale < kMinSide) continue;
          cv::resize(bgr, scaled, {}, scale, scale, cv::INTER_AREA);
          image = &scaled;
        }
        const auto output = model_->net->forward(detector::frame_to_input(*image))[0];
        for (Detection d : detector::decode(output, image->cols, image->rows, options_)) {
          d.box = cv::Rect2d(d.box.x / scale, d.box.y / scale, d.box.width / scale,
                             d.box.height / scale) &
                  cv::Rect2d(0, 0, bgr.cols, bgr.rows);
          found.push_back(d);
        }
      }
      found = non_maximum_suppression(std::move(found), options_.nms_iou);
      if (static_cast<int>(found.size()) > options_.max_detections) {
        found.resize(static_cast<std::size_t>(options_.max_detections));
      }
      return found;
    } catch (const std::exception& e) {
      return Error{"cnn: " + model::first_line(e.what())};
    }
  }

  std::string name() const override { return "cnn"; }

 private:
  std::shared_ptr<detector::LoadedModel>
      model_;  // shared by the detectors of one file: eval mode, no state changes in forward
  CnnDetectorOptions options_;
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
