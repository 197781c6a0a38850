#include "model/pose_head.hpp"

#include "digfleet/core/pose_tracks.hpp"
#include "model/dignet.hpp"

namespace digfleet::perception::model {

torch::Tensor soft_argmax(const torch::Tensor& heatmaps) {
  const auto b = heatmaps.size(0), k = heatmaps.size(1), t = heatmaps.size(2);
  const auto h = heatmaps.size(3), w = heatmaps.size(4);
  const auto weights = heatmaps.reshape({b, k, t, h * w}).softmax(-1).view({b, k, t, h, w});
  const auto opts = heatmaps.options();
  const auto xs = (torch::arange(w, opts) * 2 + 1) / double(w) - 1;  // cell centres
  const auto ys = (torch::arange(h, opts) * 2 + 1) / double(h) - 1;
  const auto x = (weights.sum(3) * xs).sum(-1);  // (B, K, T)
  const auto y = (weights.sum(4) * ys).sum(-1);
  return torch::stack({x, y}, -1).permute({0, 2, 1, 3});  // (B, T, K, 2)
}

namespace {
// Whether each keypoint (B, T, K) is known and inside the crop, as pose_loss() counts it.
torch::Tensor counted(const torch::Tensor& truth) {
  return (truth.isnan().logical_not() & (truth.abs() <= 1)).all(-1);
}
}  // namespace

torch::Tensor pose_loss(const torch::Tensor& predicted, const torch::Tensor& truth) {
  const auto known = counted(truth).unsqueeze(-1).expand_as(truth);
  const auto count = known.sum();
  const auto error = (predicted - torch::nan_to_num(truth)).abs() * known;
  return error.sum() / count.clamp_min(1);
}

KeypointErrorSums keypoint_error_sums(const torch::Tensor& predicted, const torch::Tensor& truth) {
  const auto known = counted(truth).unsqueeze(-1).expand_as(truth).to(torch::kDouble);
  const auto clean = torch::nan_to_num(truth).to(torch::kDouble);
  const auto guess = predicted.to(torch::kDouble);
  KeypointErrorSums sums;
  sums.error = ((guess - clean).abs() * known).sum({0, 1, 3});
  sums.coordinates = known.sum({0, 1, 3});
  const int64_t t = truth.size(1);
  if (t < 2) {
    sums.motion_error = sums.motion = sums.motion_coordinates = torch::zeros_like(sums.error);
    return sums;
  }
  const auto both = known.narrow(1, 1, t - 1) * known.narrow(1, 0, t - 1);
  const auto truth_change = clean.narrow(1, 1, t - 1) - clean.narrow(1, 0, t - 1);
  const auto guess_change = guess.narrow(1, 1, t - 1) - guess.narrow(1, 0, t - 1);
  sums.motion_error = ((guess_change - truth_change).abs() * both).sum({0, 1, 3});
  sums.motion = (truth_change.abs() * both).sum({0, 1, 3});
  sums.motion_coordinates = both.sum({0, 1, 3});
  return sums;
}

PoseHeadImpl::PoseHeadImpl(int channels, int keypoints, int layers, int input_channels) {
  namespace nn = torch::nn;
  if (input_channels > 0) {
    input_ =
        register_module("input", nn::Conv3d(nn::Conv3dOptions(input_channels, channels, {1, 3, 3})
                                                .stride({1, 2, 2})
                                                .padding({0, 1, 1})
                                                .bias(false)));
    input_norm_ = register_module("input_norm", nn::BatchNorm3d(channels));
  }
  hidden_ = register_module(
      "hidden",
      nn::Conv3d(nn::Conv3dOptions(channels, channels, {1, 3, 3}).padding({0, 1, 1}).bias(false)));
  norm_ = register_module("norm", nn::BatchNorm3d(channels));
  for (int i = 1; i < layers; ++i) {
    const int64_t d = int64_t{1} << i;
    const std::string n = std::to_string(i);
    dilated_.push_back(
        register_module("hidden_" + n, nn::Conv3d(nn::Conv3dOptions(channels, channels, {1, 3, 3})
                                                      .padding({0, d, d})
                                                      .dilation({1, d, d})
                                                      .bias(false))));
    dilated_norms_.push_back(register_module("norm_" + n, nn::BatchNorm3d(channels)));
  }
  heatmaps_ = register_module("heatmaps", nn::Conv3d(nn::Conv3dOptions(channels, keypoints, 1)));
}

torch::Tensor PoseHeadImpl::forward(const torch::Tensor& features) {
  auto x = input_ ? torch::relu(input_norm_(input_(features))) : features;
  x = torch::relu(norm_(hidden_(x)));
  for (std::size_t i = 0; i < dilated_.size(); ++i) {
    x = x + torch::relu(dilated_norms_[i](dilated_[i](x)));
  }
  return soft_argmax(heatmaps_(x));
}

std::optional<PoseHeadInput> pose_head_input(const std::string& name) {
  if (name == "dada") return PoseHeadInput::kDada;
  if (name == "stem") return PoseHeadInput::kStem;
  if (name == "pixels") return PoseHeadInput::kPixels;
  return std::nullopt;
}

PoseHead make_pose_head(PoseHeadInput input, const DigNetOptions& options, int keypoints,
                        int layers) {
  switch (input) {
    case PoseHeadInput::kStem:
      return PoseHead(stem_fine_channels(options), keypoints, layers);
    case PoseHeadInput::kPixels:
      return PoseHead(kPixelPoseChannels, keypoints, layers, options.in_channels);
    case PoseHeadInput::kDada:
      break;
  }
  return PoseHead(options.stem_channels, keypoints, layers);
}

torch::Tensor pose_head_source(PoseHeadInput input, const ClassifierOutput& out,
                               const torch::Tensor& clips) {
  switch (input) {
    case PoseHeadInput::kStem:
      return out.fine_features;
    case PoseHeadInput::kPixels:
      return clips.transpose(1, 2);  // (B, C, T, S, S)
    case PoseHeadInput::kDada:
      break;
  }
  return out.features;
}

PoseStreamImpl::PoseStreamImpl(int keypoints, int embedding, int classes, double dropout,
                               int width) {
  namespace nn = torch::nn;
  layers_ = register_module("layers", nn::Sequential());
  int in = 2 * keypoints + 2;
  for (int i = 0; i < 3; ++i) {
    layers_->push_back(nn::Conv1d(nn::Conv1dOptions(in, width, 3).padding(1).bias(false)));
    layers_->push_back(nn::BatchNorm1d(width));
    layers_->push_back(nn::ReLU());
    in = width;
  }
  head_ = register_module("head", CosineHead(2 * width, embedding, classes, dropout));
}

ClassifierOutput PoseStreamImpl::forward(const torch::Tensor& keypoints) {
  const auto pelvis = keypoints.select(2, kPosePelvis);  // (B, T, 2)
  const auto body = (keypoints - pelvis.unsqueeze(2)).flatten(2);
  const auto path = pelvis - pelvis.select(1, 0).unsqueeze(1);
  const auto x = torch::cat({body, path}, 2).transpose(1, 2);  // (B, 2K + 2, T)
  const auto h = layers_->forward(x);
  return head_->forward(torch::cat({h.mean(2), std::get<0>(h.max(2))}, 1));
}

torch::Tensor warped_keypoints(const torch::Tensor& keypoints, const torch::Tensor& theta,
                               const torch::Tensor& flipped) {
  // The warp sends output point p to input point q = L p + c (theta = [L | c]); a keypoint at q
  // appears at p = L^-1 (q - c).
  const auto linear = theta.narrow(2, 0, 2);                   // (B, 2, 2)
  const auto offset = theta.select(2, 2).view({-1, 1, 1, 2});  // (B, 1, 1, 2)
  const auto inverse = torch::linalg_inv(linear);              // (B, 2, 2)
  const auto moved = torch::einsum("bij,btkj->btki", {inverse, keypoints - offset});
  auto order = torch::empty({keypoints.size(2)}, torch::kLong);
  for (int64_t k = 0; k < keypoints.size(2); ++k) {
    order[k] = k < kPoseKeypointCount ? mirrored_keypoint(static_cast<int>(k)) : k;
  }
  const auto swapped = moved.index_select(2, order);
  return torch::where(flipped.view({-1, 1, 1, 1}), swapped, moved);
}

}  // namespace digfleet::perception::model
