#pragma once
// The pose route (ModelConfig::architecture "pose-route"): a pose network reads the performer's
// keypoints from every frame of a clip's pixels, and the pose oracle's temporal network (the pose
// stream) classifies their trajectories. The two-stage recognizer that the pose oracle and the
// pose heads' errors point to (docs/results.md, "A pose network, then the oracle's temporal
// network"). Private to digfleet_perception.

#include <torch/torch.h>

#include "model/classifier.hpp"
#include "model/pose_head.hpp"

namespace digfleet::perception::model {

// The pose network: a small U-Net of 2-D convolutions on each frame (all six channels: RGB,
// flow, depth), down to S/2, S/4 and S/8 (dilated there, so that a hand's heatmap sees the whole
// person), back up to S/2 with skip connections; one heatmap per keypoint at S/2, a soft arg-max.
// `width` channels at S/2, twice that at S/4, four times at S/8. It reads a clip as every
// classifier does (with_input_options(): the flow zeroed, motion RGB, the flow gain, as asked).
struct PoseInputOptions {
  bool use_flow = true;
  bool motion_rgb = false;
  double flow_gain = 1.0;
};

class PoseNetworkImpl : public torch::nn::Module {
 public:
  PoseNetworkImpl(int in_channels, int width, int keypoints, PoseInputOptions input = {});
  // clips (B, T, C, S, S), any floating type -> keypoints (B, T, K, 2) in the crops' coordinates
  // (soft_argmax()).
  torch::Tensor forward(const torch::Tensor& clips);

 private:
  torch::nn::Sequential down2_ = nullptr, down4_ = nullptr, down8_ = nullptr;
  torch::nn::Sequential lateral4_ = nullptr, up4_ = nullptr, lateral2_ = nullptr, up2_ = nullptr;
  torch::nn::Conv2d heatmaps_ = nullptr;
  PoseInputOptions input_;
};
TORCH_MODULE(PoseNetwork);

// The keypoints a temporal network takes: unknown ones (NaN) at the crop's centre. Pure.
torch::Tensor known_keypoints(const torch::Tensor& keypoints);

// The pose route as a classifier: the pose network's keypoints (returned in
// ClassifierOutput::keypoints) through the pose stream. Trained in two stages
// (pose_route_training.hpp), not end to end.
class PoseRouteImpl : public ClassifierImpl {
 public:
  PoseRouteImpl(int in_channels, int width, int keypoints, int embedding, int classes,
                double dropout, PoseInputOptions input = {});
  ClassifierOutput forward(const torch::Tensor& clip) override;

  PoseNetwork& pose_network() { return pose_network_; }
  PoseStream& temporal() { return temporal_; }

 private:
  PoseNetwork pose_network_ = nullptr;
  PoseStream temporal_ = nullptr;
};

}  // namespace digfleet::perception::model
