#pragma once
// A pose reader's error against the generator's keypoints, summed per keypoint over clips and
// reported by keypoint and by distance band (crop half-widths and, about, image pixels), with how
// much of each keypoint's motion between frames it follows. Shared by bench_pose_head_error and
// bench_pose_network.

#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "digfleet/core/pose_tracks.hpp"
#include "model/pose_head.hpp"

namespace digfleet::bench {

// The summed errors of a group of clips, per keypoint.
struct KeypointSums {
  torch::Tensor error = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor error_px = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor coordinates = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion_error = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion_coordinates = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  int clips = 0;

  void add(const perception::model::KeypointErrorSums& s, double pixels_per_unit, int count);
};

// Clips' errors, filed in the whole and in each clip's distance band (0-5, ..., 25-30, 30+ m).
class KeypointReport {
 public:
  // One clip: predicted and truth keypoints (1, T, K, 2) at `distance_m`.
  void add(const torch::Tensor& predicted, const torch::Tensor& truth, double distance_m);
  // Prints the tables on stdout and returns them as JSON ("clips", "all_keypoints", "arm",
  // "keypoints", "arm_by_distance", "all_by_distance").
  nlohmann::json report() const;

 private:
  KeypointSums all_;
  std::vector<KeypointSums> bands_ = std::vector<KeypointSums>(7);
};

}  // namespace digfleet::bench
