#include "model/pose_network.hpp"

#include <initializer_list>
#include <vector>

namespace digfleet::perception::model {
namespace {

namespace nn = torch::nn;

// One 2-D convolution, then batch norm and ReLU, for each (in, out, stride, dilation, kernel).
struct Convolution {
  int in, out, stride = 1, dilation = 1, kernel = 3;
};

nn::Sequential convolutions_bn_relu(std::initializer_list<Convolution> convolutions) {
  nn::Sequential sequence;
  for (const Convolution& c : convolutions) {
    sequence->push_back(nn::Conv2d(nn::Conv2dOptions(c.in, c.out, c.kernel)
                                       .stride(c.stride)
                                       .padding(c.dilation * (c.kernel / 2))
                                       .dilation(c.dilation)
                                       .bias(false)));
    sequence->push_back(nn::BatchNorm2d(c.out));
    sequence->push_back(nn::ReLU());
  }
  return sequence;
}

// Nearest-neighbour upsampling by 2 of (N, C, h, w).
torch::Tensor doubled(const torch::Tensor& x) {
  namespace F = nn::functional;
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{2 * x.size(2), 2 * x.size(3)})
                               .mode(torch::kNearest));
}

}  // namespace

PoseNetworkImpl::PoseNetworkImpl(int in_channels, int width, int keypoints, PoseInputOptions input)
    : input_(input) {
  const int w = width;
  down2_ = register_module("down2", convolutions_bn_relu({{in_channels, w / 2, 2}, {w / 2, w}}));
  down4_ = register_module("down4", convolutions_bn_relu({{w, 2 * w, 2}, {2 * w, 2 * w}}));
  down8_ =
      register_module("down8", convolutions_bn_relu({{2 * w, 4 * w, 2}, {4 * w, 4 * w, 1, 2}}));
  lateral4_ = register_module("lateral4", convolutions_bn_relu({{4 * w, 2 * w, 1, 1, 1}}));
  up4_ = register_module("up4", convolutions_bn_relu({{2 * w, 2 * w}}));
  lateral2_ = register_module("lateral2", convolutions_bn_relu({{2 * w, w, 1, 1, 1}}));
  up2_ = register_module("up2", convolutions_bn_relu({{w, w}}));
  heatmaps_ = register_module("heatmaps", nn::Conv2d(nn::Conv2dOptions(w, keypoints, 1)));
}

torch::Tensor PoseNetworkImpl::forward(const torch::Tensor& clips) {
  const int64_t b = clips.size(0), t = clips.size(1);
  const auto x = with_input_options(clips.to(torch::kFloat).transpose(1, 2), input_.use_flow,
                                    input_.motion_rgb, input_.flow_gain)
                     .transpose(1, 2)
                     .flatten(0, 1);  // (B T, C, S, S)
  const auto at2 = down2_->forward(x);
  const auto at4 = down4_->forward(at2);
  const auto at8 = down8_->forward(at4);
  const auto up4 = up4_->forward(at4 + lateral4_->forward(doubled(at8)));
  const auto up2 = up2_->forward(at2 + lateral2_->forward(doubled(up4)));
  const auto maps = heatmaps_->forward(up2);  // (B T, K, S/2, S/2)
  const auto k = maps.size(1), h = maps.size(2), w = maps.size(3);
  return soft_argmax(maps.view({b, t, k, h, w}).transpose(1, 2));
}

torch::Tensor known_keypoints(const torch::Tensor& keypoints) {
  return torch::nan_to_num(keypoints, 0.0);
}

PoseRouteImpl::PoseRouteImpl(int in_channels, int width, int keypoints, int embedding, int classes,
                             double dropout, PoseInputOptions input) {
  pose_network_ =
      register_module("pose_network", PoseNetwork(in_channels, width, keypoints, input));
  temporal_ = register_module("temporal", PoseStream(keypoints, embedding, classes, dropout));
}

ClassifierOutput PoseRouteImpl::forward(const torch::Tensor& clip) {
  const auto keypoints = pose_network_->forward(clip);
  ClassifierOutput out = temporal_->forward(known_keypoints(keypoints));
  out.keypoints = keypoints;
  return out;
}

}  // namespace digfleet::perception::model
