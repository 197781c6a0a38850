#include "model/augment.hpp"

#include <cmath>
#include <numbers>

namespace digfleet::perception::model {
namespace F = torch::nn::functional;

torch::Tensor mirrored_labels(const torch::Tensor& labels) {
  return torch::where(
      labels == kMoveRight, torch::full_like(labels, kMoveLeft),
      torch::where(labels == kMoveLeft, torch::full_like(labels, kMoveRight), labels));
}

torch::Tensor mirrored_clips(const torch::Tensor& clips) {
  auto mirrored = clips.flip({-1});
  mirrored.narrow(2, 3, 1).neg_();  // flow u changes sign
  return mirrored;
}

torch::Tensor mirrored_scores(const torch::Tensor& scores) {
  auto order = torch::arange(scores.size(1), torch::kLong);
  order[kMoveRight] = kMoveLeft;
  order[kMoveLeft] = kMoveRight;
  return scores.index_select(1, order);
}

torch::Tensor augment_batch(const torch::Tensor& clips, torch::Tensor& labels,
                            const AugmentConfig& config) {
  if (!config.enabled) return clips;
  const int64_t batch = clips.size(0);
  const int64_t frames = clips.size(1);
  const int64_t size = clips.size(3);
  auto x = clips;

  // Horizontal flip.
  const auto flip = torch::rand({batch}) < config.flip_probability;
  if (flip.any().item<bool>()) {
    x = torch::where(flip.view({batch, 1, 1, 1, 1}), mirrored_clips(x), x);
    labels = torch::where(flip, mirrored_labels(labels), labels);
  }

  // Rotation, scale and shift: output pixel p samples the input at A p + t, A = R(angle) / s, so
  // the content is scaled by s and rotated by -angle; flow vectors transform by A^-1 = s R(-angle)
  // and the person looks s times nearer (depth / s).
  const double max_angle = config.max_rotation_deg * std::numbers::pi / 180.0;
  const auto angle = (torch::rand({batch}) * 2 - 1) * max_angle;
  const auto scale =
      config.min_scale + torch::rand({batch}) * (config.max_scale - config.min_scale);
  const auto shift = (torch::rand({batch, 2}) * 2 - 1) * config.max_shift;
  const auto cos = torch::cos(angle);
  const auto sin = torch::sin(angle);
  const auto theta = torch::stack({torch::stack({cos / scale, -sin / scale, shift.select(1, 0)}, 1),
                                   torch::stack({sin / scale, cos / scale, shift.select(1, 1)}, 1)},
                                  1);  // (B, 2, 3)
  const auto planar = x.reshape({batch, frames * 6, size, size});
  const auto grid = F::affine_grid(theta, {batch, frames * 6, size, size}, false);
  x = F::grid_sample(planar, grid,
                     F::GridSampleFuncOptions()
                         .mode(torch::kBilinear)
                         .padding_mode(torch::kBorder)
                         .align_corners(false))
          .view({batch, frames, 6, size, size});
  const auto u = x.narrow(2, 3, 1);
  const auto v = x.narrow(2, 4, 1);
  const auto c = cos.view({batch, 1, 1, 1, 1});
  const auto s = sin.view({batch, 1, 1, 1, 1});
  const auto k = scale.view({batch, 1, 1, 1, 1});
  const auto u2 = k * (c * u + s * v);
  const auto v2 = k * (-s * u + c * v);
  const auto depth = x.narrow(2, 5, 1) / k;

  // Photometric changes on the standardized RGB.
  const auto contrast = 1 + (torch::rand({batch, 1, 1, 1, 1}) * 2 - 1) * config.contrast;
  const auto brightness = (torch::rand({batch, 1, 1, 1, 1}) * 2 - 1) * config.brightness;
  auto rgb = x.narrow(2, 0, 3) * contrast + brightness;
  if (config.noise_sigma > 0) rgb = rgb + torch::randn_like(rgb) * config.noise_sigma;
  return torch::cat({rgb, u2, v2, depth}, 2);
}

}  // namespace digfleet::perception::model
