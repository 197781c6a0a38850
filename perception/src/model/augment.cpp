#include "model/augment.hpp"

#include "model/pose_head.hpp"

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

torch::Tensor segment_frames(int64_t available, int64_t wanted, bool random) {
  auto frames = torch::empty({wanted}, torch::kLong);
  for (int64_t k = 0; k < wanted; ++k) {
    const int64_t first = k * available / wanted, end = (k + 1) * available / wanted;
    frames[k] = random ? torch::randint(first, end, {1}, torch::kLong).item<int64_t>()
                       : first + (end - first - 1) / 2;
  }
  return frames;
}

torch::Tensor sampled_frames(const torch::Tensor& clips, int64_t wanted, bool random) {
  const int64_t available = clips.size(1);
  if (available == wanted) return clips;
  if (!random) return clips.index_select(1, segment_frames(available, wanted, false));
  std::vector<torch::Tensor> sampled;
  for (int64_t b = 0; b < clips.size(0); ++b)
    sampled.push_back(clips[b].index_select(0, segment_frames(available, wanted, true)));
  return torch::stack(sampled);
}

torch::Tensor augment_batch(const torch::Tensor& clips, torch::Tensor& labels,
                            const AugmentConfig& config, torch::Tensor* keypoints) {
  if (!config.enabled) return clips;
  const int64_t batch = clips.size(0);
  const int64_t frames = clips.size(1);
  const int64_t size = clips.size(3);

  // Horizontal flip, folded into the warp below: a mirror is x -> -x in the sampling grid's
  // coordinates, so the flipped clips cost no pass of their own.
  const auto flip = torch::rand({batch}) < config.flip_probability;
  labels = torch::where(flip, mirrored_labels(labels), labels);
  const auto mirror = 1 - 2 * flip.to(torch::kFloat);  // -1 flipped, +1 not

  // Rotation, scale and shift: output pixel p samples the (mirrored) input at A p + t,
  // A = R(angle) / s, so the content is scaled by s and rotated by -angle; flow vectors transform
  // by A^-1 = s R(-angle) (after the mirror negates u) and the person looks s times nearer
  // (depth / s).
  const double max_angle = config.max_rotation_deg * std::numbers::pi / 180.0;
  const auto angle = (torch::rand({batch}) * 2 - 1) * max_angle;
  const auto scale =
      config.min_scale + torch::rand({batch}) * (config.max_scale - config.min_scale);
  const auto shift = (torch::rand({batch, 2}) * 2 - 1) * config.max_shift;
  const auto cos = torch::cos(angle);
  const auto sin = torch::sin(angle);
  // The mirror M = diag(-1, 1) applied after the warp's sampling point: M (A p + t).
  const auto theta = torch::stack(
      {torch::stack({mirror * cos / scale, -mirror * sin / scale, mirror * shift.select(1, 0)}, 1),
       torch::stack({sin / scale, cos / scale, shift.select(1, 1)}, 1)},
      1);  // (B, 2, 3)
  if (keypoints != nullptr && keypoints->defined()) {
    *keypoints = warped_keypoints(*keypoints, theta, flip);
  }
  const auto planar = clips.reshape({batch, frames * 6, size, size});
  const auto grid = F::affine_grid(theta, {batch, frames * 6, size, size}, false);
  auto x = F::grid_sample(planar, grid,
                          F::GridSampleFuncOptions()
                              .mode(torch::kBilinear)
                              .padding_mode(torch::kBorder)
                              .align_corners(false))
               .view({batch, frames, 6, size, size});
  // The channels are rewritten in place (x is the warp's own tensor).
  auto u = x.narrow(2, 3, 1);
  auto v = x.narrow(2, 4, 1);
  const auto c = cos.view({batch, 1, 1, 1, 1});
  const auto s = sin.view({batch, 1, 1, 1, 1});
  const auto k = scale.view({batch, 1, 1, 1, 1});
  const auto mirrored_u = u * mirror.view({batch, 1, 1, 1, 1});
  const auto u2 = k * (c * mirrored_u + s * v);
  const auto v2 = k * (c * v - s * mirrored_u);
  u.copy_(u2);
  v.copy_(v2);
  x.narrow(2, 5, 1).div_(k);

  // Photometric changes on the standardized RGB.
  const auto contrast = 1 + (torch::rand({batch, 1, 1, 1, 1}) * 2 - 1) * config.contrast;
  const auto brightness = (torch::rand({batch, 1, 1, 1, 1}) * 2 - 1) * config.brightness;
  auto rgb = x.narrow(2, 0, 3);
  rgb.mul_(contrast).add_(brightness);
  if (config.noise_sigma > 0) rgb.add_(torch::randn_like(rgb) * config.noise_sigma);
  return x;
}

}  // namespace digfleet::perception::model
