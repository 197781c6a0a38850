#pragma once
// Training the pose route (ModelConfig::architecture "pose-route") in its two stages
// (TrainConfig::pose_route): the pose network on the generator's keypoints, then the temporal
// network on the keypoints the trained pose network reads. train_model() runs it for a pose
// route's configuration; bench/pose_network.cpp runs the stages for its analyses. Private to
// digfleet_perception.

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "digfleet/perception/training.hpp"
#include "model/pose_network.hpp"

namespace digfleet::perception::model {

// Clips with the generator's keypoints, in memory.
struct PosedClipSet {
  torch::Tensor clips;      // (N, T, 6, S, S), float16 or float
  torch::Tensor keypoints;  // (N, T, K, 2) float, in the crops; NaN where unknown
  torch::Tensor labels;     // (N) int64
  int64_t size() const { return labels.defined() ? labels.size(0) : 0; }
};

// Stage 1: trains `net` on every clip of `train` (options.frames_per_clip frames of each drawn at
// random in a step) and reports each epoch's errors. `progress` (may be empty) follows the
// batches, its loss the running training error.
std::vector<PoseEpochReport> train_pose_network(
    PoseNetwork& net, const PosedClipSet& train, const PosedClipSet& val,
    const PoseRouteTraining& options, const AugmentConfig& augment,
    const std::function<void(const TrainProgress&)>& progress,
    const std::function<void(const PoseEpochReport&)>& epoch_done);

// Reads a pose network written with torch::save into `net`, whose every tensor must keep its
// shape (torch::load alone would take a network of another width); an error names the file.
Status load_pose_network(PoseNetwork& net, const std::filesystem::path& file);

// The keypoints `net` reads from every frame of `clips` (N, T, C, S, S): (N, T, K, 2), in
// inference mode, a few clips at a time.
torch::Tensor read_keypoints(PoseNetwork& net, const torch::Tensor& clips);

// Keypoints (B, T, K, 2) with the `flipped` clips ((B) bool) mirrored: x negated (the crops'
// coordinates) and left and right swapped; the others as they are. Pure.
torch::Tensor mirrored_where(const torch::Tensor& keypoints, const torch::Tensor& flipped);

// Class probabilities (N, classes) of the temporal network on keypoints (N, T, K, 2): the softmax
// of its cosines times `cosine_scale`, in inference mode.
torch::Tensor class_probabilities(PoseStream& net, const torch::Tensor& keypoints,
                                  double cosine_scale);

struct TemporalTrainingResult {
  std::vector<EpochReport> epochs;
  int best_epoch = 0;
  double best_val_accuracy = -1;
  double best_val_loss = 0;  // the best epoch's: cosine cross-entropy at cosine_scale
};

// Stage 2: trains `net` on `train_keypoints` (N, T, K, 2) and `train_labels` and leaves it with
// the weights (batch norm's statistics too) of the epoch most accurate on the validation
// keypoints, ties to the earlier. Each epoch's draws come from torch's generator seeded with
// `seed` and the epoch, so the result does not depend on what ran before.
TemporalTrainingResult train_temporal_network(
    PoseStream& net, const torch::Tensor& train_keypoints, const torch::Tensor& train_labels,
    const torch::Tensor& val_keypoints, const torch::Tensor& val_labels,
    const PoseRouteTraining& options, double cosine_scale, std::uint64_t seed,
    const std::function<void(const EpochReport&)>& epoch_done);

// Both stages for `config` (a pose route's) on clips loaded by train_model(), the model written
// to run.out. The stage-1 network is read from run.pose_network if given, else from run.out +
// ".pose-network.pt" when run.resume and it exists; a trained one is written there.
Result<TrainReport> train_pose_route(const TrainConfig& config, const TrainRun& run,
                                     const PosedClipSet& train, const PosedClipSet& val);

}  // namespace digfleet::perception::model
