#pragma once
// What GestureModel holds: its configuration and the torch module. Private.

#include "digfleet/perception/gesture_model.hpp"
#include "model/classifier.hpp"
#include "model/dignet.hpp"

namespace digfleet::perception {

struct GestureModel::Impl {
  ModelConfig config;
  model::Classifier net;  // DiG-Net or a baseline, by config.architecture
};

namespace model {
DigNetOptions to_options(const ModelConfig& config);
// (B, T, 6, S, S) float tensor from clip tensors; an error names the first clip of a wrong shape.
Result<torch::Tensor> stack_clips(const std::vector<ClipTensor>& clips, const ModelConfig& config);
}  // namespace model

}  // namespace digfleet::perception
