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

// The frames a model of `wanted` frames takes from a clip of `available` (at least `wanted`):
// `available` cut into `wanted` equal segments (segment k is frames floor(k available / wanted)
// up to floor((k + 1) available / wanted)), one frame from each, in order: drawn at random within
// its segment when `random` (TSN's segment sampling, with torch's global generator), its middle
// (the lower of two) otherwise. Every frame in order when the two are equal.
torch::Tensor segment_frames(int64_t available, int64_t wanted, bool random);

// Clips (B, T, ...) cut to `wanted` frames, each clip's frames drawn on its own when `random`
// (segment_frames()).
torch::Tensor sampled_frames(const torch::Tensor& clips, int64_t wanted, bool random);

// Returns the augmented clips; flips the labels in place where the clip was flipped. Keypoints
// (B, T, K, 2) in the crops' coordinates, when given, move with the pixels (warped_keypoints()),
// from the same random draws: a batch is augmented alike with or without them.
torch::Tensor augment_batch(const torch::Tensor& clips, torch::Tensor& labels,
                            const AugmentConfig& config, torch::Tensor* keypoints = nullptr);

// The label a horizontally mirrored clip has (move-left <-> move-right). Pure.
torch::Tensor mirrored_labels(const torch::Tensor& labels);

// Clips (B, T, 6, S, S) mirrored left to right: every channel flipped along x and flow u negated.
// Pure.
torch::Tensor mirrored_clips(const torch::Tensor& clips);

// Class scores (B, classes) of mirrored clips as scores of the clips themselves: the move-right
// and move-left columns swapped. Pure.
torch::Tensor mirrored_scores(const torch::Tensor& scores);

}  // namespace digfleet::perception::model
