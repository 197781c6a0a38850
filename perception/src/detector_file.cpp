#include "digfleet/perception/detector_file.hpp"

#include <memory>

#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/range_detector.hpp"

namespace digfleet::perception {

Result<DetectorFactory> load_detector_file(const std::filesystem::path& file) {
  const std::string extension = file.extension().string();
  if (extension == ".pt") return load_cnn_detector(file);
  if (extension == ".yml" || extension == ".yaml") {
    auto model = RangeDetectorModel::load(file);
    if (!model) return model.error();
    auto shared = std::make_shared<const RangeDetectorModel>(std::move(model).value());
    return DetectorFactory([shared] { return make_range_detector(*shared); });
  }
  return Error{file.string() +
               ": unknown detector model kind (a range model is .yml, a cnn model .pt)"};
}

}  // namespace digfleet::perception
