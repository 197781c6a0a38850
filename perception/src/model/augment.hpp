#pragma once
// The paper's augmentations on a batch of clip tensors (B, T, 6, S, S), all in one affine
// resampling: horizontal flip (which swaps move-left and move-right and negates flow u), rotation,
// scale and shift (a random crop), with the flow vectors and the depth channel transformed to
// match; then brightness, contrast and noise on the RGB channels. Uses torch's global generator.

#include <torch/torch.h>

#include "digfleet/perception/training.hpp"

namespace digfleet::perception::model {

inline constexpr int kMoveRight = 3;
inline constexpr int kMoveLeft = 4;

// Returns the augmented clips; flips the labels in place where the clip was flipped.
torch::Tensor augment_batch(const torch::Tensor& clips, torch::Tensor& labels,
                            const AugmentConfig& config);

// The label a horizontally mirrored clip has (move-left <-> move-right). Pure.
torch::Tensor mirrored_labels(const torch::Tensor& labels);

// Clips (B, T, 6, S, S) mirrored left to right: every channel flipped along x and flow u negated.
// Pure.
torch::Tensor mirrored_clips(const torch::Tensor& clips);

// Class scores (B, classes) of mirrored clips as scores of the clips themselves: the move-right
// and move-left columns swapped. Pure.
torch::Tensor mirrored_scores(const torch::Tensor& scores);

}  // namespace digfleet::perception::model
