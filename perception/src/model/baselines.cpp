#include "model/baselines.hpp"

#include <cmath>

#include "digfleet/perception/gesture_model.hpp"

namespace digfleet::perception::model {
namespace F = torch::nn::functional;
namespace {

using Shape3 = torch::ExpandingArray<3>;

torch::nn::Sequential conv3d_bn(int in, int out, Shape3 kernel, Shape3 stride, Shape3 padding,
                                int groups = 1, bool relu = true) {
  torch::nn::Sequential s;
  s->push_back(torch::nn::Conv3d(torch::nn::Conv3dOptions(in, out, kernel)
                                     .stride(stride)
                                     .padding(padding)
                                     .groups(groups)
                                     .bias(false)));
  s->push_back(torch::nn::BatchNorm3d(out));
  if (relu) s->push_back(torch::nn::ReLU());
  return s;
}

// An Inception block with every 2-D kernel inflated to 3-D: 1x1x1; 1x1x1 then 3x3x3; 1x1x1
// then two 3x3x3 (the 5x5 branch, factorized); 3x3x3 max pool then 1x1x1. Out = 4 x branch.
class InflatedInceptionImpl : public torch::nn::Module {
 public:
  InflatedInceptionImpl(int in, int out) {
    const int b = out / 4;
    single_ = register_module("single", conv3d_bn(in, b, 1, 1, 0));
    narrow_ = register_module("narrow", conv3d_bn(in, b, 1, 1, 0));
    narrow_->extend(*conv3d_bn(b, b, 3, 1, 1));
    wide_ = register_module("wide", conv3d_bn(in, b / 2, 1, 1, 0));
    wide_->extend(*conv3d_bn(b / 2, b, 3, 1, 1));
    wide_->extend(*conv3d_bn(b, b, 3, 1, 1));
    pool_ = register_module("pool", conv3d_bn(in, out - 3 * b, 1, 1, 0));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto pooled = F::max_pool3d(x, F::MaxPool3dFuncOptions(3).stride(1).padding(1));
    return torch::cat(
        {single_->forward(x), narrow_->forward(x), wide_->forward(x), pool_->forward(pooled)}, 1);
  }

 private:
  torch::nn::Sequential single_ = nullptr, narrow_ = nullptr, wide_ = nullptr, pool_ = nullptr;
};
TORCH_MODULE(InflatedInception);

// Squeeze and excitation over channels.
class SqueezeExciteImpl : public torch::nn::Module {
 public:
  explicit SqueezeExciteImpl(int channels) {
    const int hidden = std::max(4, channels / 16);
    reduce_ =
        register_module("reduce", torch::nn::Conv3d(torch::nn::Conv3dOptions(channels, hidden, 1)));
    expand_ =
        register_module("expand", torch::nn::Conv3d(torch::nn::Conv3dOptions(hidden, channels, 1)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto s = F::adaptive_avg_pool3d(x, F::AdaptiveAvgPool3dFuncOptions(1));
    return x * torch::sigmoid(expand_(torch::relu(reduce_(s))));
  }

 private:
  torch::nn::Conv3d reduce_ = nullptr, expand_ = nullptr;
};
TORCH_MODULE(SqueezeExcite);

// X3D's residual block: 1x1x1 expand, depth-wise 3x3x3 (spatial stride), SE, swish, 1x1x1 project.
class X3dBlockImpl : public torch::nn::Module {
 public:
  X3dBlockImpl(int in, int out, int stride, double expansion) {
    const int inner = static_cast<int>(std::lround(out * expansion));
    expand_ = register_module("expand", conv3d_bn(in, inner, 1, 1, 0));
    depthwise_ = register_module(
        "depthwise", conv3d_bn(inner, inner, 3, {1, stride, stride}, 1, inner, /*relu=*/false));
    excite_ = register_module("excite", SqueezeExcite(inner));
    project_ = register_module("project", conv3d_bn(inner, out, 1, 1, 0, 1, /*relu=*/false));
    if (in != out || stride != 1) {
      shortcut_ = register_module("shortcut",
                                  conv3d_bn(in, out, 1, {1, stride, stride}, 0, 1, /*relu=*/false));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    auto y = F::silu(excite_(depthwise_->forward(expand_->forward(x))));
    y = project_->forward(y);
    return torch::relu(y + (shortcut_ ? shortcut_->forward(x) : x));
  }

 private:
  torch::nn::Sequential expand_ = nullptr, depthwise_ = nullptr, project_ = nullptr,
                        shortcut_ = nullptr;
  SqueezeExcite excite_ = nullptr;
};
TORCH_MODULE(X3dBlock);

// Multi-head self-attention over the middle axis of (N, L, D).
class SelfAttentionImpl : public torch::nn::Module {
 public:
  SelfAttentionImpl(int dim, int heads) : heads_(heads) {
    qkv_ = register_module("qkv", torch::nn::Linear(dim, 3 * dim));
    project_ = register_module("project", torch::nn::Linear(dim, dim));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto n = x.size(0), l = x.size(1), d = x.size(2);
    const auto qkv = qkv_(x).view({n, l, 3, heads_, d / heads_}).permute({2, 0, 3, 1, 4});
    const auto q = qkv[0], k = qkv[1], v = qkv[2];  // (N, H, L, D/H)
    const auto weights =
        torch::softmax(torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(d / heads_)), -1);
    return project_(torch::matmul(weights, v).transpose(1, 2).reshape({n, l, d}));
  }

 private:
  int heads_;
  torch::nn::Linear qkv_ = nullptr, project_ = nullptr;
};
TORCH_MODULE(SelfAttention);

// TimeSformer's divided space-time block on tokens (B, T, P, D).
class DividedBlockImpl : public torch::nn::Module {
 public:
  DividedBlockImpl(int dim, int heads, double dropout) {
    using LN = torch::nn::LayerNorm;
    using LNO = torch::nn::LayerNormOptions;
    time_norm_ = register_module("time_norm", LN(LNO({dim})));
    time_ = register_module("time", SelfAttention(dim, heads));
    space_norm_ = register_module("space_norm", LN(LNO({dim})));
    space_ = register_module("space", SelfAttention(dim, heads));
    mlp_norm_ = register_module("mlp_norm", LN(LNO({dim})));
    mlp_ = register_module(
        "mlp", torch::nn::Sequential(torch::nn::Linear(dim, 2 * dim), torch::nn::GELU(),
                                     torch::nn::Dropout(dropout), torch::nn::Linear(2 * dim, dim)));
  }
  torch::Tensor forward(torch::Tensor x) {
    const auto b = x.size(0), t = x.size(1), p = x.size(2), d = x.size(3);
    // Temporal attention: each patch position attends across the frames.
    auto by_patch = x.permute({0, 2, 1, 3}).reshape({b * p, t, d});
    by_patch = by_patch + time_(time_norm_(by_patch));
    x = by_patch.view({b, p, t, d}).permute({0, 2, 1, 3});
    // Spatial attention: each frame's patches attend to each other.
    auto by_frame = x.reshape({b * t, p, d});
    by_frame = by_frame + space_(space_norm_(by_frame));
    x = by_frame.view({b, t, p, d});
    return x + mlp_->forward(mlp_norm_(x));
  }

 private:
  torch::nn::LayerNorm time_norm_ = nullptr, space_norm_ = nullptr, mlp_norm_ = nullptr;
  SelfAttention time_ = nullptr, space_ = nullptr;
  torch::nn::Sequential mlp_ = nullptr;
};
TORCH_MODULE(DividedBlock);

// 2-D basic residual block.
class ResidualBlock2dImpl : public torch::nn::Module {
 public:
  ResidualBlock2dImpl(int in, int out, int stride) {
    using C = torch::nn::Conv2d;
    using CO = torch::nn::Conv2dOptions;
    body_ = register_module(
        "body", torch::nn::Sequential(C(CO(in, out, 3).stride(stride).padding(1).bias(false)),
                                      torch::nn::BatchNorm2d(out), torch::nn::ReLU(),
                                      C(CO(out, out, 3).padding(1).bias(false)),
                                      torch::nn::BatchNorm2d(out)));
    if (in != out || stride != 1) {
      shortcut_ = register_module(
          "shortcut", torch::nn::Sequential(C(CO(in, out, 1).stride(stride).bias(false)),
                                            torch::nn::BatchNorm2d(out)));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return torch::relu(body_->forward(x) + (shortcut_ ? shortcut_->forward(x) : x));
  }

 private:
  torch::nn::Sequential body_ = nullptr, shortcut_ = nullptr;
};
TORCH_MODULE(ResidualBlock2d);

torch::Tensor global_average(const torch::Tensor& x) {
  return x.flatten(2).mean(2);
}

}  // namespace

BaselineOptions baseline_options(const ModelConfig& c) {
  BaselineOptions o;
  o.classes = kClassCount;
  o.frames = c.frames;
  o.size = c.size;
  o.input_pool = c.input_pool;
  o.width = c.stem_channels;
  o.tokens = c.graph_channels;
  o.heads = c.heads;
  o.layers = c.transformer_layers;
  o.embedding = c.embedding;
  o.dropout = c.dropout;
  o.use_flow = c.use_flow;
  o.motion_rgb = c.motion_rgb;
  o.flow_gain = c.flow_gain;
  return o;
}

namespace {
// The clip as every baseline takes it: channels first, pooled, flow zeroed where asked.
torch::Tensor baseline_input(const torch::Tensor& clip, const BaselineOptions& o) {
  return with_input_options(channels_first_pooled(clip, o.input_pool), o.use_flow, o.motion_rgb,
                            o.flow_gain);
}
}  // namespace

CosineHeadImpl::CosineHeadImpl(int features, int embedding, int classes, double dropout) {
  dropout_ = register_module("dropout", torch::nn::Dropout(dropout));
  embed_ = register_module("embed", torch::nn::Linear(features, embedding));
  prototypes_ = register_parameter("prototypes", torch::randn({classes, embedding}));
}

ClassifierOutput CosineHeadImpl::forward(const torch::Tensor& pooled) {
  return cosine_output(embed_(dropout_(pooled)), prototypes_);
}

I3dImpl::I3dImpl(BaselineOptions o) : options_(o) {
  const int w = o.width;
  stem_ = register_module("stem", conv3d_bn(o.in_channels, w, 3, {1, 2, 2}, 1));
  inception_ = register_module("inception", torch::nn::ModuleList());
  inception_->push_back(InflatedInception(w, 2 * w));
  inception_->push_back(InflatedInception(2 * w, 4 * w));
  head_ = register_module("head", CosineHead(4 * w, o.embedding, o.classes, o.dropout));
}

ClassifierOutput I3dImpl::forward(const torch::Tensor& clip) {
  auto x = stem_->forward(baseline_input(clip, options_));
  // Spatial max pool after the stem, then a space-time one between the Inception blocks.
  x = F::max_pool3d(x, F::MaxPool3dFuncOptions({1, 3, 3}).stride({1, 2, 2}).padding({0, 1, 1}));
  x = inception_[0]->as<InflatedInception>()->forward(x);
  x = F::max_pool3d(x, F::MaxPool3dFuncOptions(3).stride(2).padding(1));
  x = inception_[1]->as<InflatedInception>()->forward(x);
  return head_(global_average(x));
}

X3dImpl::X3dImpl(BaselineOptions o) : options_(o) {
  const int w = o.width;
  constexpr double kExpansion = 2.25;  // X3D's inverted-bottleneck ratio
  stem_ = register_module("stem", conv3d_bn(o.in_channels, w, {1, 3, 3}, {1, 2, 2}, {0, 1, 1}, 1,
                                            /*relu=*/false));
  stem_->extend(*conv3d_bn(w, w, {3, 1, 1}, 1, {1, 0, 0}, w));  // depth-wise temporal
  stages_ = register_module("stages", torch::nn::Sequential());
  stages_->push_back(X3dBlock(w, w, 2, kExpansion));
  stages_->push_back(X3dBlock(w, 2 * w, 2, kExpansion));
  stages_->push_back(X3dBlock(2 * w, 2 * w, 1, kExpansion));
  stages_->push_back(X3dBlock(2 * w, 4 * w, 2, kExpansion));
  conv5_ = register_module("conv5", conv3d_bn(4 * w, 8 * w, 1, 1, 0));
  head_ = register_module("head", CosineHead(8 * w, o.embedding, o.classes, o.dropout));
}

ClassifierOutput X3dImpl::forward(const torch::Tensor& clip) {
  auto x = stem_->forward(baseline_input(clip, options_));
  x = conv5_->forward(stages_->forward(x));
  return head_(global_average(x));
}

TimeSformerImpl::TimeSformerImpl(BaselineOptions o) : options_(o) {
  const int side = o.size / o.input_pool / o.patch;
  embed_ = register_module(
      "embed",
      torch::nn::Conv3d(torch::nn::Conv3dOptions(o.in_channels, o.tokens, {1, o.patch, o.patch})
                            .stride({1, o.patch, o.patch})));
  space_position_ =
      register_parameter("space_position", 0.02 * torch::randn({side * side, o.tokens}));
  time_position_ = register_parameter("time_position", 0.02 * torch::randn({o.frames, o.tokens}));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < o.layers; ++i)
    blocks_->push_back(DividedBlock(o.tokens, o.heads, o.dropout / 2));
  norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.tokens})));
  head_ = register_module("head", CosineHead(o.tokens, o.embedding, o.classes, o.dropout));
}

ClassifierOutput TimeSformerImpl::forward(const torch::Tensor& clip) {
  const auto patches = embed_(baseline_input(clip, options_));  // (B, D, T, h, w)
  auto x = patches.flatten(3).permute({0, 2, 3, 1});            // (B, T, P, D)
  x = x + space_position_.unsqueeze(0).unsqueeze(0) + time_position_.unsqueeze(0).unsqueeze(2);
  for (const auto& block : *blocks_) x = block->as<DividedBlock>()->forward(x);
  return head_(norm_(x).mean({1, 2}));
}

FrameCnnImpl::FrameCnnImpl(BaselineOptions o) : options_(o) {
  const int w = o.width;
  body_ = register_module("body", torch::nn::Sequential());
  body_->push_back(torch::nn::Conv2d(
      torch::nn::Conv2dOptions(o.in_channels, w, 3).stride(2).padding(1).bias(false)));
  body_->push_back(torch::nn::BatchNorm2d(w));
  body_->push_back(torch::nn::ReLU());
  body_->push_back(ResidualBlock2d(w, w, 1));
  body_->push_back(ResidualBlock2d(w, 2 * w, 2));
  body_->push_back(ResidualBlock2d(2 * w, 4 * w, 2));
  head_ = register_module("head", CosineHead(4 * w, o.embedding, o.classes, o.dropout));
}

ClassifierOutput FrameCnnImpl::forward(const torch::Tensor& clip) {
  // One frame: the middle representative frame, (B, 6, S, S).
  const auto frame = baseline_input(clip, options_).select(2, clip.size(1) / 2);
  return head_(global_average(body_->forward(frame)));
}

}  // namespace digfleet::perception::model
