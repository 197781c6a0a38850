#pragma once
// DiG-Net (paper section 2.5) in libtorch: a 3-D convolutional stem over the clip tensor, DADA
// blocks (motion-depth contextual offsets, ray sampling along the flow scaled by k/z, learned tap
// weights g_k(z, |flow|), Beer-Lambert correction exp(eta z)), spatio-temporal graph blocks,
// a Graph Transformer encoder with Laplacian positional encoding and an adjacency attention bias,
// mean pooling (eq. 4) and a cosine prototype head. Private to digfleet_perception.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "model/classifier.hpp"
#include "model/inference_conv.hpp"
#include "model/pose_head.hpp"

namespace digfleet::perception::model {

struct DigNetOptions {
  int in_channels = 6;         // R, G, B, flow u, v, depth z
  int classes = 13;            // m
  int frames = 8;              // T: representative frames
  int size = 64;               // S: crop side (pixels)
  int input_pool = 1;          // average-pool the clip by this factor before the stem
  int stem_downsample = 4;     // the stem's stride: DADA runs at S / input_pool / this
  int stem_channels = 32;      // C0 after the stem, at S/4 x S/4
  bool deep_stem = false;      // ModelConfig::stem == "deep" or "strided"
  bool strided_stem = false;   // ModelConfig::stem == "strided": no convolution at S/2
  int graph_channels = 64;     // C of the graph nodes, at T/2 x S/8 x S/8
  int dada_blocks = 2;         // successive DADA modules
  int ray_half_taps = 2;       // K: taps k in [-K, K]
  double dada_ray_step = 1.0;  // alpha at the start (feature pixels per tap at z = 1)
  int stg_blocks = 2;          // spatio-temporal graph blocks
  int transformer_layers = 2;  // Graph Transformer encoder layers
  int heads = 4;               // attention heads
  int laplacian_dims = 8;      // Laplacian eigenvectors in the positional encoding
  int embedding = 64;          // normalized embedding e
  double dropout = 0.2;        // after the encoder
  // Ablation switches (paper table tab:Ablation).
  bool use_dada = true;
  bool use_stg = true;
  bool use_transformer = true;
  bool use_flow = true;     // false: flow channels zeroed at the input
  bool motion_rgb = false;  // true: RGB minus its mean over the frames
  double flow_gain = 1.0;   // the flow channels are multiplied by this at the input
  // A second stream that reads the keypoints off the features after DADA and classifies their
  // trajectories (pose_head.hpp), its gradient stopped at the keypoints; the two streams' cosines
  // are averaged.
  bool pose_stream = false;
};

// Contextual offset net + ray sampling + tap weights + attenuation correction (eqs. 1-3).
// Input features (B, C, T, H, W), depth z (B, 1, T, H, W) in the tensor's units (z / 30 m),
// flow (B, 2, T, H, W) in feature-map pixels per frame.
class DadaBlockImpl : public torch::nn::Module {
 public:
  DadaBlockImpl(int channels, int half_taps, double ray_step = 1.0);
  torch::Tensor forward(const torch::Tensor& features, const torch::Tensor& depth,
                        const torch::Tensor& flow);
  // Ray sampling positions (eq. 1) for every tap, in feature pixels relative to each position:
  // (B*T, 2K+1, H, W, 2) as (dx, dy). Exposed for tests.
  torch::Tensor tap_offsets(const torch::Tensor& features, const torch::Tensor& depth,
                            const torch::Tensor& flow);
  torch::Tensor eta() const { return eta_; }

 private:
  int half_taps_;
  InferenceConv3d offset_hidden_ = nullptr;
  InferenceConv3d offset_out_ = nullptr;
  InferenceConv3d tap_hidden_ = nullptr;
  InferenceConv3d tap_out_ = nullptr;
  InferenceConv3d mix_ = nullptr;
  torch::nn::BatchNorm3d norm_ = nullptr;
  torch::Tensor step_;  // log of the ray step length alpha (feature pixels at z = 1)
  torch::Tensor eta_;   // Beer-Lambert coefficient (per unit of z)
};
TORCH_MODULE(DadaBlock);

// ST-GCN-style block over nodes (B, C, T, V): spatial message passing with the normalized grid
// adjacency (self and neighbour partitions), then a temporal convolution over frames, residual.
class StGraphBlockImpl : public torch::nn::Module {
 public:
  StGraphBlockImpl(int channels, const torch::Tensor& spatial_adjacency, int temporal_kernel);
  torch::Tensor forward(const torch::Tensor& nodes);

 private:
  InferenceConv2d self_ = nullptr;
  InferenceConv2d neighbours_ = nullptr;
  torch::nn::BatchNorm2d spatial_norm_ = nullptr;
  InferenceConv2d temporal_ = nullptr;
  torch::nn::BatchNorm2d temporal_norm_ = nullptr;
  torch::Tensor adjacency_;  // (V, V), row-normalized, no self loops
};
TORCH_MODULE(StGraphBlock);

// Pre-norm transformer layer over tokens (B, N, C) with a learned per-head adjacency bias.
class GraphTransformerLayerImpl : public torch::nn::Module {
 public:
  GraphTransformerLayerImpl(int channels, int heads, double dropout);
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& adjacency);

 private:
  int heads_;
  torch::nn::LayerNorm norm1_ = nullptr;
  torch::nn::LayerNorm norm2_ = nullptr;
  torch::nn::Linear qkv_ = nullptr;
  torch::nn::Linear project_ = nullptr;
  torch::nn::Linear ffn1_ = nullptr;
  torch::nn::Linear ffn2_ = nullptr;
  torch::nn::Dropout drop_ = nullptr;
  torch::Tensor adjacency_bias_;  // (heads): weight of the graph adjacency in the attention logits
};
TORCH_MODULE(GraphTransformerLayer);

using DigNetOutput = ClassifierOutput;

// One convolution of DiG-Net's stem (each followed by batch norm and ReLU): channels in and out,
// and its kernel, stride and padding as (t, y, x).
struct StemConvolution {
  int in = 0, out = 0;
  std::vector<int64_t> kernel, stride, padding;
};
// The stem's convolutions in order, for the options' stem (deep or basic, strided or not, its
// downsampling); the network is built from this list. Pure.
std::vector<StemConvolution> stem_convolutions(const DigNetOptions& options);

// Channels of DiG-Net's stem features at half the pooled crop's side (DigNetOutput::
// fine_features): those of the last convolution there, in stem_convolutions(). Pure.
int stem_fine_channels(const DigNetOptions& options);

class DigNetImpl : public ClassifierImpl {
 public:
  explicit DigNetImpl(DigNetOptions options = {});
  // clip: (B, T, 6, S, S) as stored by the front end.
  DigNetOutput forward(const torch::Tensor& clip) override;
  const DigNetOptions& options() const { return options_; }

 private:
  DigNetOptions options_;
  torch::nn::Sequential stem_ = nullptr;
  torch::nn::ModuleList dada_ = nullptr;
  torch::nn::Sequential down_ = nullptr;
  torch::nn::ModuleList stg_ = nullptr;
  torch::nn::ModuleList transformer_ = nullptr;
  torch::nn::Linear positional_ = nullptr;
  torch::nn::Dropout dropout_ = nullptr;
  torch::nn::Linear embed_ = nullptr;
  PoseHead pose_head_ = nullptr;  // with the pose stream only
  PoseStream pose_stream_ = nullptr;
  torch::Tensor prototypes_;          // (m, E) class prototypes theta
  torch::Tensor laplacian_encoding_;  // (N, laplacian_dims) buffer
  torch::Tensor graph_adjacency_;     // (N, N) buffer: spatio-temporal node adjacency
};
TORCH_MODULE(DigNet);

// Graph helpers, pure. Nodes of a T x H x W grid are numbered (t * H + y) * W + x.
// 8-neighbour spatial adjacency of an H x W grid, row-normalized, no self loops: (HW, HW).
torch::Tensor grid_adjacency(int height, int width);
// Spatial (8-neighbour) plus temporal (same position, adjacent frames) adjacency, 0/1: (N, N).
torch::Tensor spatio_temporal_adjacency(int frames, int height, int width);
// The `dims` eigenvectors of the symmetric normalized Laplacian after the trivial one: (N, dims).
torch::Tensor laplacian_positional_encoding(const torch::Tensor& adjacency, int dims);

}  // namespace digfleet::perception::model
