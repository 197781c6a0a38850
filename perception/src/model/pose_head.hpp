#pragma once
// Pose supervision (TrainConfig::pose_loss_weight): a small head reads the performer's keypoints
// off DiG-Net's features after the DADA blocks, one heatmap per keypoint and frame turned into
// coordinates by a soft arg-max, and its L1 error joins the training loss. The generator knows
// every joint in every frame (the pose oracle, docs/results.md, "What the generated gestures
// allow"); the class label alone tells the network nothing about where the hands are. The head
// lives in training only: the model file does not hold it and inference never runs it.
// Private to digfleet_perception.

#include <torch/torch.h>

#include <optional>
#include <string>

#include "model/baselines.hpp"

namespace digfleet::perception::model {

// Expected (x, y) of each heatmap under its spatial softmax: heatmaps (B, K, T, h, w) ->
// (B, T, K, 2) in grid_sample's coordinates (-1 at the left or top edge, +1 at the right or
// bottom; cell j's centre at (2 j + 1) / w - 1). Pure.
torch::Tensor soft_argmax(const torch::Tensor& heatmaps);

// Mean absolute error over the coordinates whose keypoint is known (not NaN) and inside the crop
// (|x| and |y| at most 1), of predicted and truth keypoints (B, T, K, 2); 0 when none is. Pure.
torch::Tensor pose_loss(const torch::Tensor& predicted, const torch::Tensor& truth);

// Where a pose head's error lies (bench/pose_head_error.cpp): for predicted and truth keypoints
// (B, T, K, 2), per keypoint (K), the summed absolute error over both coordinates of the
// keypoints pose_loss() counts, and how many coordinates that is. The same for the motion, the
// change from each frame to the next (both frames counted): `motion_error` sums
// |(predicted change) - (truth change)|, `motion` sums |truth change|, the error of a head that
// saw no motion at all. Pure.
struct KeypointErrorSums {
  torch::Tensor error;               // (K)
  torch::Tensor coordinates;         // (K)
  torch::Tensor motion_error;        // (K)
  torch::Tensor motion;              // (K)
  torch::Tensor motion_coordinates;  // (K)
};
KeypointErrorSums keypoint_error_sums(const torch::Tensor& predicted, const torch::Tensor& truth);

class PoseHeadImpl : public torch::nn::Module {
 public:
  // `layers` 3x3 convolutions in each frame before the heatmaps; those after the first are
  // residual, dilated 2, 4, ... feature pixels, so that a keypoint sees the whole person. With
  // `input_channels`, the head has a stem of its own first: a strided 3x3 convolution from that
  // many input channels (the clip's pixels) to `channels`, so that it reads the pose at half the
  // crop's side.
  PoseHeadImpl(int channels, int keypoints, int layers = 1, int input_channels = 0);
  // features (B, C, T, h, w) -> keypoints (B, T, K, 2), as soft_argmax().
  torch::Tensor forward(const torch::Tensor& features);

 private:
  torch::nn::Conv3d input_ = nullptr;  // with input_channels only
  torch::nn::BatchNorm3d input_norm_ = nullptr;
  torch::nn::Conv3d hidden_ = nullptr;
  torch::nn::BatchNorm3d norm_ = nullptr;
  std::vector<torch::nn::Conv3d> dilated_;
  std::vector<torch::nn::BatchNorm3d> dilated_norms_;
  torch::nn::Conv3d heatmaps_ = nullptr;
};
TORCH_MODULE(PoseHead);

struct DigNetOptions;  // dignet.hpp, which includes this header

// What a training's pose head reads (TrainConfig::pose_head_features): DiG-Net's features after
// DADA ("dada"), its stem's features at half the pooled crop's side ("stem"), or the clip's own
// pixels at full resolution through a stem of the head's own ("pixels").
enum class PoseHeadInput { kDada, kStem, kPixels };
// The input of a name as above; nullopt for another name. Pure.
std::optional<PoseHeadInput> pose_head_input(const std::string& name);
// Channels of the head's own stem on the pixels.
inline constexpr int kPixelPoseChannels = 16;
// A pose head for `input` on a DiG-Net of `options`.
PoseHead make_pose_head(PoseHeadInput input, const DigNetOptions& options, int keypoints,
                        int layers);
// The tensor that head reads from a forward pass over `clips` (B, T, C, S, S).
torch::Tensor pose_head_source(PoseHeadInput input, const ClassifierOutput& out,
                               const torch::Tensor& clips);

// The pose stream (ModelConfig::pose_stream): classifies the trajectories of the keypoints the
// pose head reads, as the pose oracle's network does (bench/pose_ceiling.cpp): the keypoints
// relative to the pelvis and the pelvis's path from its first frame, three temporal convolutions
// (3 frames wide, `width` channels), mean and max pooled over the frames, then a cosine head.
class PoseStreamImpl : public torch::nn::Module {
 public:
  PoseStreamImpl(int keypoints, int embedding, int classes, double dropout, int width = 128);
  // keypoints (B, T, K, 2) -> embedding and cosines to the stream's own prototypes.
  ClassifierOutput forward(const torch::Tensor& keypoints);

 private:
  torch::nn::Sequential layers_ = nullptr;
  CosineHead head_ = nullptr;
};
TORCH_MODULE(PoseStream);

// Keypoints (B, T, K, 2) of clips after augment_batch() warped them: each clip's points moved as
// its pixels were (flip, rotation, scale, shift: theta (B, 2, 3) maps an output point p to the
// input point theta (p, 1)), and a flipped clip's left and right keypoints swapped (`flipped`,
// (B) bool). Pure.
torch::Tensor warped_keypoints(const torch::Tensor& keypoints, const torch::Tensor& theta,
                               const torch::Tensor& flipped);

}  // namespace digfleet::perception::model
