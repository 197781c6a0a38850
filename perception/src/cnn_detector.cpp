// The CNN person detector behind the PersonDetector interface.

#include "digfleet/perception/cnn_detector.hpp"

#include "detector/center_net.hpp"

namespace digfleet::perception {
namespace {

// Smaller images hold no person the network can place (a 50 m person is about 20 px tall).
constexpr int kMinSide = 16;  // pixels

class CnnDetector final : public PersonDetector {
 public:
  CnnDetector(detector::LoadedModel model, CnnDetectorOptions options)
      : model_(std::move(model)), options_(options) {}

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"cnn: expected a BGR frame"};
    if (bgr.rows < kMinSide || bgr.cols < kMinSide) return std::vector<Detection>{};
    try {
      c10::InferenceMode inference;
      const auto output = model_.net->forward(detector::frame_to_input(bgr))[0];
      return detector::decode(output, bgr.cols, bgr.rows, options_);
    } catch (const std::exception& e) {
      const std::string message = e.what();
      return Error{"cnn: " + message.substr(0, message.find('\n'))};
    }
  }

  std::string name() const override { return "cnn"; }

 private:
  detector::LoadedModel model_;
  CnnDetectorOptions options_;
};

}  // namespace

Result<std::unique_ptr<PersonDetector>> make_cnn_detector(const std::filesystem::path& model_file,
                                                          CnnDetectorOptions options) {
  auto model = detector::load_model(model_file);
  if (!model) return model.error();
  return std::unique_ptr<PersonDetector>(
      std::make_unique<CnnDetector>(std::move(model).value(), options));
}

}  // namespace digfleet::perception
