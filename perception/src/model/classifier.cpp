#include "model/classifier.hpp"

#include <stdexcept>

#include "model/baselines.hpp"
#include "model/model_impl.hpp"

namespace digfleet::perception::model {

Classifier make_classifier(const ModelConfig& config) {
  const std::string& a = config.architecture;
  if (a == "dignet") return DigNet(to_options(config)).ptr();
  const BaselineOptions options = baseline_options(config);
  if (a == "i3d") return std::make_shared<I3dImpl>(options);
  if (a == "x3d") return std::make_shared<X3dImpl>(options);
  if (a == "timesformer") return std::make_shared<TimeSformerImpl>(options);
  if (a == "frame-cnn") return std::make_shared<FrameCnnImpl>(options);
  throw std::invalid_argument("unknown architecture '" + a + "'");
}

}  // namespace digfleet::perception::model
