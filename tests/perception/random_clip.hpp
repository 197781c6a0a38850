#pragma once
// Clip tensors of normal noise in a model's shape, for the tests that reach the model's
// internals (they include libtorch).

#include <torch/torch.h>

#include <cstdint>

#include "digfleet/perception/clip_tensor.hpp"
#include "digfleet/perception/gesture_model.hpp"

namespace digfleet::perception::testing_support {

// A batch of clips as the network takes them: (batch, frames, channels, size, size).
inline torch::Tensor random_clips(int batch, const ModelConfig& c) {
  return torch::randn({batch, c.frames, ClipTensor::kChannels, c.size, c.size});
}

// One clip tensor, fixed by the seed.
inline ClipTensor random_clip(const ModelConfig& c, std::uint64_t seed) {
  torch::manual_seed(seed);
  const auto values = random_clips(1, c).contiguous();
  ClipTensor clip;
  clip.frames = c.frames;
  clip.size = c.size;
  clip.data.assign(values.data_ptr<float>(), values.data_ptr<float>() + values.numel());
  return clip;
}

}  // namespace digfleet::perception::testing_support
