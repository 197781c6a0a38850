#pragma once
// The one interface every gesture classifier network implements (DiG-Net and the baselines of
// the paper's comparison table): a clip batch in, unit embeddings and cosines to the class
// prototypes out, so that the same losses (RSTDAL, cross-entropy), trainer, model files and
// metrics serve them all. Private to digfleet_perception.

#include <torch/torch.h>

#include <memory>

namespace digfleet::perception {
struct ModelConfig;
}

namespace digfleet::perception::model {

struct ClassifierOutput {
  torch::Tensor embedding;  // (B, E), unit norm
  torch::Tensor cosine;     // (B, m): <e, theta_j> with unit prototypes
  // DiG-Net's features after its DADA blocks (B, C0, T, S', S'), where training's pose head reads
  // the keypoints (pose_head.hpp); undefined for the baselines.
  torch::Tensor features;
  // DiG-Net's stem features at half the pooled crop's side (B, C, T, S'/2, S'/2), before the
  // stem's last stride (stem_fine_channels() channels), where a finer pose head reads
  // (TrainConfig::pose_head_features); undefined for the baselines.
  torch::Tensor fine_features;
  // With the pose stream (ModelConfig::pose_stream): the keypoints its pose head read, (B, T, K,
  // 2) in the crops' coordinates; undefined otherwise.
  torch::Tensor keypoints;
};

class ClassifierImpl : public torch::nn::Module {
 public:
  // clip: (B, T, 6, S, S) as stored by the front end (R, G, B, flow u, v, depth).
  virtual ClassifierOutput forward(const torch::Tensor& clip) = 0;
};
using Classifier = std::shared_ptr<ClassifierImpl>;

// (B, T, 6, S, S) -> (B, 6, T, S / pool, S / pool), flow divided by the pool factor (it is in
// crop pixels per frame). Pure.
torch::Tensor channels_first_pooled(const torch::Tensor& clip, int input_pool);
// The channels-first clip (B, 6, T, S, S) with its flow channels (u, v) zeroed. Pure.
torch::Tensor without_flow(const torch::Tensor& x);
// The channels-first clip with each RGB channel minus its mean over the T frames (what stays
// still cancels); flow and depth unchanged. Pure.
torch::Tensor with_motion_rgb(const torch::Tensor& x);
// The channels-first clip with its flow channels multiplied by `gain`. Pure.
torch::Tensor with_flow_gain(const torch::Tensor& x, double gain);
// What every network's first layer takes from the channels-first (pooled) clip: the flow zeroed
// unless `use_flow`, then motion RGB and the flow gain where asked. Pure.
torch::Tensor with_input_options(const torch::Tensor& x, bool use_flow, bool motion_rgb,
                                 double flow_gain);

// The cosine head's output from a raw (B, E) embedding and raw (m, E) prototypes: both scaled to
// unit rows (x / max(|x|, 1e-12), as torch's normalize does), then their cosines. Pure.
ClassifierOutput cosine_output(const torch::Tensor& embedding, const torch::Tensor& prototypes);

// The network `config.architecture` names, freshly initialized from torch's current seed.
// Throws on an unknown architecture (configurations are validated before they get here).
Classifier make_classifier(const ModelConfig& config);

}  // namespace digfleet::perception::model
