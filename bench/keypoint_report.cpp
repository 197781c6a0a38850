#include "keypoint_report.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

namespace digfleet::bench {
namespace {

using nlohmann::json;

constexpr std::array<const char*, kPoseKeypointCount> kKeypointNames = {
    "pelvis",     "chest",   "neck",    "head",  "shoulder_l",  "elbow_l",    "wrist_l",
    "shoulder_r", "elbow_r", "wrist_r", "hip_l", "knee_l",      "ankle_l",    "toe_l",
    "hip_r",      "knee_r",  "ankle_r", "toe_r", "fingertip_l", "fingertip_r"};
// The arm's keypoints: where the gestures are.
constexpr std::array<int, 6> kArm = {kPoseElbowL, kPoseWristL,     kPoseElbowR,
                                     kPoseWristR, kPoseFingertipL, kPoseFingertipR};
constexpr double kFocalPx = 554.256;    // the generator's camera: 640 px over 60 degrees
constexpr double kPersonHeightM = 1.7;  // the front end's assumed person height
constexpr std::array<double, 8> kBandEdgesM = {0, 5, 10, 15, 20, 25, 30, 1e9};

double ratio(const torch::Tensor& a, const torch::Tensor& b, const std::vector<int>& keys) {
  double num = 0, den = 0;
  for (const int k : keys) {
    num += a[k].item<double>();
    den += b[k].item<double>();
  }
  return den > 0 ? num / den : 0.0;
}

json group_json(const KeypointSums& s, const std::vector<int>& keys) {
  return {{"clips", s.clips},
          {"error", ratio(s.error, s.coordinates, keys)},
          {"error_px", ratio(s.error_px, s.coordinates, keys)},
          {"motion", ratio(s.motion, s.motion_coordinates, keys)},
          {"motion_error", ratio(s.motion_error, s.motion_coordinates, keys)}};
}

}  // namespace

void KeypointSums::add(const perception::model::KeypointErrorSums& s, double pixels_per_unit,
                       int count) {
  error += s.error;
  error_px += s.error * pixels_per_unit;
  coordinates += s.coordinates;
  motion_error += s.motion_error;
  motion += s.motion;
  motion_coordinates += s.motion_coordinates;
  clips += count;
}

void KeypointReport::add(const torch::Tensor& predicted, const torch::Tensor& truth,
                         double distance_m) {
  const auto sums = perception::model::keypoint_error_sums(predicted, truth);
  // Image pixels per crop half-width, about: the cache keeps no squares, and the person fills
  // about 85 % of the crop's height (CropConfig::user_to_image_ratio 10), a 1.7 m person
  // focal * 1.7 / d pixels tall. An extended arm widens the box and the crop past this.
  const double person_px = kFocalPx * kPersonHeightM / std::max(distance_m, 0.5);
  const double half_width_px = person_px / 0.85 / 2;
  const int clips = static_cast<int>(predicted.size(0));
  all_.add(sums, half_width_px, clips);
  for (std::size_t b = 0; b + 1 < kBandEdgesM.size(); ++b) {
    if (distance_m >= kBandEdgesM[b] && distance_m < kBandEdgesM[b + 1]) {
      bands_[b].add(sums, half_width_px, clips);
    }
  }
}

json KeypointReport::report() const {
  std::vector<int> every(kPoseKeypointCount), arm(kArm.begin(), kArm.end());
  for (int k = 0; k < kPoseKeypointCount; ++k) every[static_cast<std::size_t>(k)] = k;
  json report = {{"clips", all_.clips},
                 {"all_keypoints", group_json(all_, every)},
                 {"arm", group_json(all_, arm)}};
  std::printf("%-12s %10s %10s %10s %12s\n", "keypoint", "error", "~image px", "motion",
              "motion err");
  for (int k = 0; k < kPoseKeypointCount; ++k) {
    const json g = group_json(all_, {k});
    report["keypoints"][kKeypointNames[static_cast<std::size_t>(k)]] = g;
    std::printf("%-12s %10.4f %10.2f %10.4f %12.4f\n", kKeypointNames[static_cast<std::size_t>(k)],
                g["error"].get<double>(), g["error_px"].get<double>(), g["motion"].get<double>(),
                g["motion_error"].get<double>());
  }
  std::printf("%-12s %10s %10s %10s %10s %12s\n", "band (m)", "all", "arm", "~arm px", "arm motion",
              "motion err");
  for (std::size_t b = 0; b + 1 < kBandEdgesM.size(); ++b) {
    if (bands_[b].clips == 0) continue;
    char name[32];
    if (b + 2 == kBandEdgesM.size()) {
      std::snprintf(name, sizeof(name), "%g+", kBandEdgesM[b]);
    } else {
      std::snprintf(name, sizeof(name), "%g-%g", kBandEdgesM[b], kBandEdgesM[b + 1]);
    }
    const json g = group_json(bands_[b], arm);
    report["arm_by_distance"][name] = g;
    report["all_by_distance"][name] = group_json(bands_[b], every);
    std::printf("%-12s %10.4f %10.4f %10.2f %10.4f %12.4f\n", name,
                report["all_by_distance"][name]["error"].get<double>(), g["error"].get<double>(),
                g["error_px"].get<double>(), g["motion"].get<double>(),
                g["motion_error"].get<double>());
  }
  return report;
}

}  // namespace digfleet::bench
