#include "model/dignet.hpp"

#include "digfleet/core/pose_tracks.hpp"

#include <cmath>

namespace digfleet::perception::model {
namespace F = torch::nn::functional;

namespace {

// Appends Conv3d (no bias) + BatchNorm3d + ReLU to a sequence.
void add_conv_bn_relu(torch::nn::Sequential& sequence, int in, int out, std::vector<int64_t> kernel,
                      std::vector<int64_t> stride, std::vector<int64_t> padding) {
  sequence->push_back(InferenceConv3d(
      torch::nn::Conv3dOptions(in, out, kernel).stride(stride).padding(padding).bias(false)));
  sequence->push_back(torch::nn::BatchNorm3d(out));
  sequence->push_back(torch::nn::ReLU());
}

// Pixel centres of an H x W map in grid_sample's normalized coordinates (align_corners = false):
// (1, 1, H, W, 2) as (x, y).
torch::Tensor base_grid(int64_t height, int64_t width, const torch::TensorOptions& options) {
  const auto xs = (torch::arange(width, options) + 0.5) * (2.0 / width) - 1.0;
  const auto ys = (torch::arange(height, options) + 0.5) * (2.0 / height) - 1.0;
  const auto grid = torch::stack(
      {xs.view({1, width}).expand({height, width}), ys.view({height, 1}).expand({height, width})},
      -1);
  return grid.view({1, 1, height, width, 2});
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// DADA

DadaBlockImpl::DadaBlockImpl(int channels, int half_taps, double ray_step) : half_taps_(half_taps) {
  const int taps = 2 * half_taps + 1;
  const int hidden = 16;
  offset_hidden_ = register_module(
      "offset_hidden",
      InferenceConv3d(
          torch::nn::Conv3dOptions(channels + 3, hidden, {1, 3, 3}).padding({0, 1, 1})));
  offset_out_ = register_module(
      "offset_out",
      InferenceConv3d(torch::nn::Conv3dOptions(hidden, 2, {1, 3, 3}).padding({0, 1, 1})));
  tap_hidden_ =
      register_module("tap_hidden", InferenceConv3d(torch::nn::Conv3dOptions(2, hidden, 1)));
  tap_out_ = register_module("tap_out", InferenceConv3d(torch::nn::Conv3dOptions(hidden, taps, 1)));
  mix_ = register_module(
      "mix", InferenceConv3d(torch::nn::Conv3dOptions(channels, channels, 1).bias(false)));
  norm_ = register_module("norm", torch::nn::BatchNorm3d(channels));
  // Offsets start at zero, so the block starts as pure ray sampling along the flow.
  torch::NoGradGuard no_grad;
  offset_out_->weight.zero_();
  offset_out_->bias.zero_();
  // alpha = ray_step feature pixels per tap at z = 1.
  step_ = register_parameter("log_step", torch::full({1}, std::log(ray_step)));
  eta_ = register_parameter("eta", torch::zeros({1}));  // no correction at the start
}

torch::Tensor DadaBlockImpl::tap_offsets(const torch::Tensor& features, const torch::Tensor& depth,
                                         const torch::Tensor& flow) {
  const int64_t batch = features.size(0);
  const int64_t frames = features.size(2);
  const int64_t height = features.size(3);
  const int64_t width = features.size(4);
  const int taps = 2 * half_taps_ + 1;
  // Motion-depth contextual offset net: a residual offset (bounded to +-2 feature pixels).
  const auto context = torch::cat({features, depth, flow}, 1);
  const auto residual = 2.0 * torch::tanh(offset_out_(torch::relu(offset_hidden_(context))));
  // Eq. 1: S_k = p + (k / z) f_hat, f_hat = (u, v) / (|(u, v)| + eps). z is in the tensor's
  // depth units (z / 30 m) and clamped at 0.25 (7.5 m), so the ray stays within a few feature
  // pixels for near people; alpha scales it, learned.
  const auto flow_norm = flow.norm(2, 1, /*keepdim=*/true);
  const auto direction = flow / (flow_norm + 1e-3);
  const auto ray = direction * (torch::exp(step_) / depth.clamp_min(0.25));  // (B, 2, T, H, W)
  const auto k =
      torch::arange(-half_taps_, half_taps_ + 1, features.options()).view({1, taps, 1, 1, 1, 1});
  const auto offsets = residual.unsqueeze(1) + k * ray.unsqueeze(1);  // (B, P, 2, T, H, W)
  return offsets.permute({0, 3, 1, 4, 5, 2}).reshape({batch * frames, taps, height, width, 2});
}

torch::Tensor DadaBlockImpl::forward(const torch::Tensor& features, const torch::Tensor& depth,
                                     const torch::Tensor& flow) {
  const int64_t batch = features.size(0);
  const int64_t channels = features.size(1);
  const int64_t frames = features.size(2);
  const int64_t height = features.size(3);
  const int64_t width = features.size(4);
  const int taps = 2 * half_taps_ + 1;
  const int64_t n = batch * frames;

  const auto offsets = tap_offsets(features, depth, flow);
  const auto scale = torch::tensor({2.0 / width, 2.0 / height}, features.options());
  const auto grid = (base_grid(height, width, features.options()) + offsets * scale)
                        .reshape({n, taps * height, width, 2});
  const auto planar = features.permute({0, 2, 1, 3, 4}).reshape({n, channels, height, width});
  // All taps in one call: the grid stacks the 2K+1 sampling maps along the height.
  const auto sampled = F::grid_sample(planar, grid,
                                      F::GridSampleFuncOptions()
                                          .mode(torch::kBilinear)
                                          .padding_mode(torch::kBorder)
                                          .align_corners(false))
                           .view({n, channels, taps, height, width});
  // Eq. 2: g_k(z, |flow|), normalized over the taps.
  const auto cues = torch::cat({depth, flow.norm(2, 1, true)}, 1);
  const auto weights = torch::softmax(tap_out_(torch::relu(tap_hidden_(cues))), 1)
                           .permute({0, 2, 1, 3, 4})
                           .reshape({n, 1, taps, height, width});
  auto warped = (sampled * weights).sum(2).view({batch, frames, channels, height, width});
  warped = norm_(mix_(warped.permute({0, 2, 1, 3, 4})));
  // Eq. 3: Beer-Lambert correction.
  const auto corrected = warped * torch::exp(eta_ * depth);
  return torch::relu(features + corrected);
}

// ---------------------------------------------------------------------------------------------
// Spatio-temporal graph

StGraphBlockImpl::StGraphBlockImpl(int channels, const torch::Tensor& spatial_adjacency,
                                   int temporal_kernel) {
  self_ = register_module("self", InferenceConv2d(torch::nn::Conv2dOptions(channels, channels, 1)));
  neighbours_ = register_module(
      "neighbours", InferenceConv2d(torch::nn::Conv2dOptions(channels, channels, 1).bias(false)));
  spatial_norm_ = register_module("spatial_norm", torch::nn::BatchNorm2d(channels));
  temporal_ = register_module(
      "temporal", InferenceConv2d(torch::nn::Conv2dOptions(channels, channels, {temporal_kernel, 1})
                                      .padding({temporal_kernel / 2, 0})
                                      .bias(false)));
  temporal_norm_ = register_module("temporal_norm", torch::nn::BatchNorm2d(channels));
  adjacency_ = register_buffer("adjacency", spatial_adjacency.clone());
}

torch::Tensor StGraphBlockImpl::forward(const torch::Tensor& nodes) {
  // Spatial message passing: each node gathers the mean of its grid neighbours (A X), then the
  // self and neighbour partitions get their own weights (ST-GCN's partition strategy).
  const auto gathered = torch::matmul(nodes, adjacency_.t());
  auto y = torch::relu(spatial_norm_(self_(nodes) + neighbours_(gathered)));
  // Temporal message passing over frames.
  y = temporal_norm_(temporal_(y));
  return torch::relu(y + nodes);
}

// ---------------------------------------------------------------------------------------------
// Graph Transformer

GraphTransformerLayerImpl::GraphTransformerLayerImpl(int channels, int heads, double dropout)
    : heads_(heads) {
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({channels})));
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({channels})));
  qkv_ = register_module("qkv", torch::nn::Linear(channels, 3 * channels));
  project_ = register_module("project", torch::nn::Linear(channels, channels));
  ffn1_ = register_module("ffn1", torch::nn::Linear(channels, 2 * channels));
  ffn2_ = register_module("ffn2", torch::nn::Linear(2 * channels, channels));
  drop_ = register_module("drop", torch::nn::Dropout(dropout));
  adjacency_bias_ = register_parameter("adjacency_bias", torch::ones({heads}));
}

torch::Tensor GraphTransformerLayerImpl::forward(const torch::Tensor& tokens,
                                                 const torch::Tensor& adjacency) {
  const int64_t batch = tokens.size(0);
  const int64_t count = tokens.size(1);
  const int64_t channels = tokens.size(2);
  const int64_t head_dim = channels / heads_;
  const auto qkv = qkv_(norm1_(tokens))
                       .view({batch, count, 3, heads_, head_dim})
                       .permute({2, 0, 3, 1, 4});  // (3, B, heads, N, d)
  const auto q = qkv[0];
  const auto k = qkv[1];
  const auto v = qkv[2];
  // Attention logits with the graph in them: neighbours get a learned bonus per head.
  const auto logits =
      torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(head_dim)) +
      adjacency_bias_.view({1, heads_, 1, 1}) * adjacency.view({1, 1, count, count});
  const auto attention = drop_(torch::softmax(logits, -1));
  const auto mixed = torch::matmul(attention, v).transpose(1, 2).reshape({batch, count, channels});
  auto x = tokens + drop_(project_(mixed));
  return x + drop_(ffn2_(torch::gelu(ffn1_(norm2_(x)))));
}

// ---------------------------------------------------------------------------------------------
// Graph helpers

torch::Tensor grid_adjacency(int height, int width) {
  const int count = height * width;
  auto adjacency = torch::zeros({count, count});
  auto a = adjacency.accessor<float, 2>();
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int ny = y + dy;
          const int nx = x + dx;
          if ((dx == 0 && dy == 0) || ny < 0 || ny >= height || nx < 0 || nx >= width) continue;
          a[y * width + x][ny * width + nx] = 1.0F;
        }
      }
    }
  }
  return adjacency / adjacency.sum(1, true);
}

torch::Tensor spatio_temporal_adjacency(int frames, int height, int width) {
  const int per_frame = height * width;
  const auto spatial = (grid_adjacency(height, width) > 0).to(torch::kFloat);
  auto adjacency = torch::zeros({frames * per_frame, frames * per_frame});
  for (int t = 0; t < frames; ++t) {
    adjacency.narrow(0, t * per_frame, per_frame)
        .narrow(1, t * per_frame, per_frame)
        .copy_(spatial);
    if (t + 1 < frames) {
      const auto eye = torch::eye(per_frame);
      adjacency.narrow(0, t * per_frame, per_frame)
          .narrow(1, (t + 1) * per_frame, per_frame)
          .copy_(eye);
      adjacency.narrow(0, (t + 1) * per_frame, per_frame)
          .narrow(1, t * per_frame, per_frame)
          .copy_(eye);
    }
  }
  return adjacency;
}

torch::Tensor laplacian_positional_encoding(const torch::Tensor& adjacency, int dims) {
  const auto a = adjacency.to(torch::kDouble);
  const auto inv_sqrt_degree = a.sum(1).clamp_min(1e-12).rsqrt();
  const auto normalized = inv_sqrt_degree.view({-1, 1}) * a * inv_sqrt_degree.view({1, -1});
  const auto laplacian = torch::eye(a.size(0), a.options()) - normalized;
  const auto [values, vectors] = torch::linalg_eigh(laplacian, "L");
  (void)values;
  auto encoding = vectors.narrow(1, 1, dims).clone();
  // Fix each eigenvector's sign (make its largest-magnitude entry positive) so the encoding
  // does not depend on the eigen solver's choice.
  const auto index = encoding.abs().argmax(0);
  const auto signs = torch::sign(encoding.gather(0, index.view({1, -1})));
  return (encoding * signs).to(torch::kFloat);
}

// ---------------------------------------------------------------------------------------------
// DiG-Net

std::vector<StemConvolution> stem_convolutions(const DigNetOptions& options) {
  const int c0 = options.stem_channels;
  std::vector<StemConvolution> stem;
  if (options.deep_stem) {
    // Space-time from the first layer (motion between neighbouring frames), and a 3x3
    // convolution at each scale before its stride, as inflated image networks have.
    // The strided variant goes on from S/2 at once, with half the channels there: a 3x3
    // convolution at S/2 costs 4 times one at S/4.
    const int first = options.strided_stem ? c0 / 2 : c0;
    stem.push_back({options.in_channels, first, {3, 3, 3}, {1, 2, 2}, {1, 1, 1}});
    int channels = first;
    for (int reach = 4; reach <= options.stem_downsample; reach *= 2) {
      if (!(options.strided_stem && reach == 4)) {
        stem.push_back({channels, c0, {1, 3, 3}, {1, 1, 1}, {0, 1, 1}});
        channels = c0;
      }
      stem.push_back({channels, c0, {1, 3, 3}, {1, 2, 2}, {0, 1, 1}});
      channels = c0;
    }
    stem.push_back({c0, c0, {3, 3, 3}, {1, 1, 1}, {1, 1, 1}});
  } else {
    stem.push_back({options.in_channels, 16, {1, 3, 3}, {1, 2, 2}, {0, 1, 1}});
    stem.push_back({16, c0, {1, 3, 3}, {1, 2, 2}, {0, 1, 1}});
    if (options.stem_downsample == 8) stem.push_back({c0, c0, {1, 3, 3}, {1, 2, 2}, {0, 1, 1}});
    stem.push_back({c0, c0, {3, 1, 1}, {1, 1, 1}, {1, 0, 0}});
  }
  return stem;
}

int stem_fine_channels(const DigNetOptions& options) {
  int reach = 1, channels = 0;
  for (const StemConvolution& conv : stem_convolutions(options)) {
    reach *= static_cast<int>(conv.stride[1]);
    if (reach == 2) channels = conv.out;
  }
  return channels;
}

DigNetImpl::DigNetImpl(DigNetOptions options) : options_(options) {
  const int c0 = options.stem_channels;
  const int c = options.graph_channels;
  stem_ = register_module("stem", torch::nn::Sequential());
  for (const StemConvolution& conv : stem_convolutions(options)) {
    add_conv_bn_relu(stem_, conv.in, conv.out, conv.kernel, conv.stride, conv.padding);
  }
  dada_ = register_module("dada", torch::nn::ModuleList());
  for (int i = 0; i < options.dada_blocks; ++i)
    dada_->push_back(DadaBlock(c0, options.ray_half_taps, options.dada_ray_step));
  down_ = register_module("down", torch::nn::Sequential());
  add_conv_bn_relu(down_, c0, c, {3, 3, 3}, {2, 2, 2}, {1, 1, 1});

  const int frames = (options.frames + 1) / 2;
  const int side = (options.size / options.input_pool / options.stem_downsample + 1) / 2;
  stg_ = register_module("stg", torch::nn::ModuleList());
  const auto spatial = grid_adjacency(side, side);
  for (int i = 0; i < options.stg_blocks; ++i) {
    stg_->push_back(StGraphBlock(c, spatial, std::min(3, 2 * (frames / 2) + 1)));
  }
  transformer_ = register_module("transformer", torch::nn::ModuleList());
  for (int i = 0; i < options.transformer_layers; ++i) {
    transformer_->push_back(GraphTransformerLayer(c, options.heads, options.dropout / 2));
  }
  graph_adjacency_ =
      register_buffer("graph_adjacency", spatio_temporal_adjacency(frames, side, side));
  laplacian_encoding_ =
      register_buffer("laplacian_encoding",
                      laplacian_positional_encoding(graph_adjacency_, options.laplacian_dims));
  positional_ = register_module("positional", torch::nn::Linear(options.laplacian_dims, c));
  dropout_ = register_module("dropout", torch::nn::Dropout(options.dropout));
  embed_ = register_module("embed", torch::nn::Linear(c, options.embedding));
  if (options.pose_stream) {
    pose_head_ = register_module("pose_head", PoseHead(c0, kPoseKeypointCount));
    pose_stream_ = register_module("pose_stream", PoseStream(kPoseKeypointCount, options.embedding,
                                                             options.classes, options.dropout));
  }
  prototypes_ =
      register_parameter("prototypes", torch::randn({options.classes, options.embedding}));
}

DigNetOutput DigNetImpl::forward(const torch::Tensor& clip) {
  TORCH_CHECK(clip.dim() == 5 && clip.size(2) == options_.in_channels, "DiG-Net expects (B, T, ",
              options_.in_channels, ", S, S), got ", clip.sizes());
  // DADA samples along the flow as measured (zeroed when the flow is switched off); the stem sees
  // the input options applied.
  auto x = channels_first_pooled(clip, options_.input_pool);  // (B, 6, T, S', S')
  if (!options_.use_flow) x = without_flow(x);
  // The stem module by module, keeping the last activation at half the input's side.
  auto features = with_input_options(x, options_.use_flow, options_.motion_rgb, options_.flow_gain);
  const int64_t fine_side = (x.size(3) + 1) / 2;
  torch::Tensor fine_features;
  for (auto& layer : *stem_) {
    features = layer.forward(features);
    if (features.size(3) == fine_side && layer.ptr()->as<torch::nn::ReLUImpl>() != nullptr) {
      fine_features = features;
    }
  }
  if (options_.use_dada) {
    // Depth and flow at the feature resolution; flow in feature pixels (the stem's stride).
    const int64_t k = options_.stem_downsample;
    const auto depth = F::avg_pool3d(x.narrow(1, 5, 1), F::AvgPool3dFuncOptions({1, k, k}));
    const auto flow =
        F::avg_pool3d(x.narrow(1, 3, 2), F::AvgPool3dFuncOptions({1, k, k})) / double(k);
    for (const auto& block : *dada_)
      features = block->as<DadaBlock>()->forward(features, depth, flow);
  }
  const auto graph = down_->forward(features);  // (B, C, T', H', W')
  auto nodes = graph.flatten(3);                // (B, C, T', V)
  if (options_.use_stg) {
    for (const auto& block : *stg_) nodes = block->as<StGraphBlock>()->forward(nodes);
  }
  auto tokens = nodes.flatten(2).transpose(1, 2);  // (B, N, C), node (t * H' + y) * W' + x
  if (options_.use_transformer) {
    tokens = tokens + positional_(laplacian_encoding_).unsqueeze(0);
    for (const auto& layer : *transformer_) {
      tokens = layer->as<GraphTransformerLayer>()->forward(tokens, graph_adjacency_);
    }
  }
  const auto pooled = tokens.mean(1);  // eq. 4
  DigNetOutput out = cosine_output(embed_(dropout_(pooled)), prototypes_);
  out.features = features;
  out.fine_features = fine_features;
  if (options_.pose_stream) {
    out.keypoints = pose_head_->forward(features);
    // The stream classifies the keypoints as they are read: its gradient stops at them, so
    // that only pose supervision moves the head (through the keypoints, classification pulled
    // them off the pose: docs/results.md, "Pose supervision").
    out.cosine = 0.5 * (out.cosine + pose_stream_->forward(out.keypoints.detach()).cosine);
  }
  return out;
}

}  // namespace digfleet::perception::model
