#pragma once
// Fusion of several robots' recognition windows of the same person into one set of class scores
// for the interpreter: a weighted mean of the probabilities, each window weighted by its
// confidence and by how close the robot is (w = confidence / (1 + (d / d_ref)^2): a robot at the
// reference distance counts half as much as one at the person's feet, at 2 d_ref a fifth).
// Pure functions.

#include <string>
#include <vector>

#include "digfleet/interpreter/token.hpp"
#include "digfleet/scenarios/scenario.hpp"

namespace digfleet::scenarios {

struct RobotWindow {
  std::string robot;
  double time_s = 0.0;  // s, the window's last frame
  std::array<double, interpreter::kGestureCount> probabilities{};
  double confidence = 0.0;  // its top probability
  double distance_m = 0.0;  // m, robot to person
};

struct FusedScores {
  interpreter::ClassScores scores;
  std::vector<std::string> contributors;  // robots whose windows were fused, in input order
  std::vector<double> weights;            // their normalized weights (sum 1)
};

// w = confidence / (1 + (distance / reference_distance)^2), >= 0.
double fusion_weight(double confidence, double distance_m, const FusionSettings& settings);

// Fuses the windows no older than max_age_s before `now_s`; an empty input (or every window too
// old) gives null scores (null = 1) with no contributors. All-zero weights average equally.
FusedScores fuse_windows(const std::vector<RobotWindow>& windows, double now_s,
                         const FusionSettings& settings);

}  // namespace digfleet::scenarios
