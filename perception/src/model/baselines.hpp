#pragma once
// The baselines of the paper's comparison table, sized for a CPU but faithful in structure, each
// behind the classifier interface DiG-Net implements (the same clip tensor in, the same cosine
// prototype head out, so the same losses, trainer and metrics apply):
// - I3D: an inflated Inception 3-D CNN (2-D Inception blocks with every kernel inflated to 3-D);
// - X3D: an efficient 3-D CNN of inverted bottlenecks (expand, depth-wise 3x3x3, squeeze and
//   excitation, swish, project) after a spatial then depth-wise temporal stem;
// - TimeSformer: a patch-embedding transformer with divided space-time attention (temporal
//   attention across frames at each patch, then spatial attention within each frame);
// - FrameCnn: a 2-D residual CNN that sees one frame, the middle one (the paper's n = 1 case).
// Widths come from the model configuration: stem_channels is the CNNs' base width, and the
// TimeSformer uses graph_channels, heads and transformer_layers. Private to digfleet_perception.

#include <torch/torch.h>

#include "model/classifier.hpp"

namespace digfleet::perception::model {

struct BaselineOptions {
  int in_channels = 6;
  int classes = 13;
  int frames = 8;
  int size = 64;
  int input_pool = 1;       // average-pool the crops by this factor first (flow scaled with them)
  int width = 32;           // CNN base width (channels after the stem)
  int tokens = 64;          // TimeSformer token width
  int heads = 4;            // TimeSformer attention heads
  int layers = 2;           // TimeSformer blocks
  int patch = 8;            // TimeSformer patch side (pixels after pooling)
  int embedding = 64;       // normalized embedding e
  double dropout = 0.2;     // before the embedding
  bool use_flow = true;     // false: flow channels zeroed at the input
  bool motion_rgb = false;  // true: RGB minus its mean over the frames
  double flow_gain = 1.0;   // the flow channels are multiplied by this at the input
};
BaselineOptions baseline_options(const ModelConfig& config);

// Dropout, a linear embedding, unit normalization and cosines to learned unit prototypes.
class CosineHeadImpl : public torch::nn::Module {
 public:
  CosineHeadImpl(int features, int embedding, int classes, double dropout);
  ClassifierOutput forward(const torch::Tensor& pooled);  // pooled: (B, features)

 private:
  torch::nn::Dropout dropout_ = nullptr;
  torch::nn::Linear embed_ = nullptr;
  torch::Tensor prototypes_;
};
TORCH_MODULE(CosineHead);

class I3dImpl : public ClassifierImpl {
 public:
  explicit I3dImpl(BaselineOptions options);
  ClassifierOutput forward(const torch::Tensor& clip) override;

 private:
  BaselineOptions options_;
  torch::nn::Sequential stem_ = nullptr;
  torch::nn::ModuleList inception_ = nullptr;
  CosineHead head_ = nullptr;
};

class X3dImpl : public ClassifierImpl {
 public:
  explicit X3dImpl(BaselineOptions options);
  ClassifierOutput forward(const torch::Tensor& clip) override;

 private:
  BaselineOptions options_;
  torch::nn::Sequential stem_ = nullptr;
  torch::nn::Sequential stages_ = nullptr;
  torch::nn::Sequential conv5_ = nullptr;
  CosineHead head_ = nullptr;
};

class TimeSformerImpl : public ClassifierImpl {
 public:
  explicit TimeSformerImpl(BaselineOptions options);
  ClassifierOutput forward(const torch::Tensor& clip) override;

 private:
  BaselineOptions options_;
  torch::nn::Conv3d embed_ = nullptr;
  torch::Tensor space_position_;  // (P, D)
  torch::Tensor time_position_;   // (T, D)
  torch::nn::ModuleList blocks_ = nullptr;
  torch::nn::LayerNorm norm_ = nullptr;
  CosineHead head_ = nullptr;
};

class FrameCnnImpl : public ClassifierImpl {
 public:
  explicit FrameCnnImpl(BaselineOptions options);
  ClassifierOutput forward(const torch::Tensor& clip) override;

 private:
  BaselineOptions options_;
  torch::nn::Sequential body_ = nullptr;
  CosineHead head_ = nullptr;
};

}  // namespace digfleet::perception::model
