#include "model/classifier.hpp"

#include <stdexcept>

#include "digfleet/core/pose_tracks.hpp"
#include "model/baselines.hpp"
#include "model/model_impl.hpp"
#include "model/pose_network.hpp"

namespace digfleet::perception::model {
namespace F = torch::nn::functional;

torch::Tensor without_flow(const torch::Tensor& x) {
  return torch::cat({x.narrow(1, 0, 3), torch::zeros_like(x.narrow(1, 3, 2)), x.narrow(1, 5, 1)},
                    1);
}

torch::Tensor with_motion_rgb(const torch::Tensor& x) {
  const auto rgb = x.narrow(1, 0, 3);
  return torch::cat({rgb - rgb.mean(2, /*keepdim=*/true), x.narrow(1, 3, 3)}, 1);
}

torch::Tensor with_flow_gain(const torch::Tensor& x, double gain) {
  return torch::cat({x.narrow(1, 0, 3), x.narrow(1, 3, 2) * gain, x.narrow(1, 5, 1)}, 1);
}

torch::Tensor with_input_options(const torch::Tensor& x, bool use_flow, bool motion_rgb,
                                 double flow_gain) {
  auto y = use_flow ? x : without_flow(x);
  if (motion_rgb) y = with_motion_rgb(y);
  if (flow_gain != 1.0) y = with_flow_gain(y, flow_gain);
  return y;
}

torch::Tensor channels_first_pooled(const torch::Tensor& clip, int input_pool) {
  auto x = clip.permute({0, 2, 1, 3, 4});  // (B, 6, T, S, S)
  if (input_pool <= 1) return x;
  const int64_t k = input_pool;
  x = F::avg_pool3d(x, F::AvgPool3dFuncOptions({1, k, k}));
  return torch::cat({x.narrow(1, 0, 3), x.narrow(1, 3, 2) / double(k), x.narrow(1, 5, 1)}, 1);
}

namespace {
// Written out rather than through F::normalize, whose options struct GCC 12 flags as
// maybe-uninitialized under the sanitizers (inside libtorch's headers). The same operations.
torch::Tensor unit_rows(const torch::Tensor& x) {
  return x / x.norm(2, 1, /*keepdim=*/true).clamp_min(1e-12);
}
}  // namespace

ClassifierOutput cosine_output(const torch::Tensor& embedding, const torch::Tensor& prototypes) {
  const auto e = unit_rows(embedding);
  return {e, torch::matmul(e, unit_rows(prototypes).t()), {}, {}, {}};
}

Classifier make_classifier(const ModelConfig& config) {
  const std::string& a = config.architecture;
  if (a == "dignet") return DigNet(to_options(config)).ptr();
  if (a == "pose-route") {
    return std::make_shared<PoseRouteImpl>(
        ClipTensor::kChannels, config.pose_network_width, kPoseKeypointCount, config.embedding,
        kClassCount, config.dropout,
        PoseInputOptions{config.use_flow, config.motion_rgb, config.flow_gain});
  }
  const BaselineOptions options = baseline_options(config);
  if (a == "i3d") return std::make_shared<I3dImpl>(options);
  if (a == "x3d") return std::make_shared<X3dImpl>(options);
  if (a == "timesformer") return std::make_shared<TimeSformerImpl>(options);
  if (a == "frame-cnn") return std::make_shared<FrameCnnImpl>(options);
  throw std::invalid_argument("unknown architecture '" + a + "'");
}

}  // namespace digfleet::perception::model
