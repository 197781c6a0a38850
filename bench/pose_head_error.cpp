// Where a pose head's error lies: the keypoints read by a trained pose head (pose supervision's
// head from a training checkpoint, or a model's own pose stream) against the generator's truth,
// on a cache made with `digfleet preprocess --poses`, per keypoint and per distance band, in crop
// half-widths and, about, in image pixels; and how much of each keypoint's motion from frame to
// frame the head follows. An analysis for issue 4 (docs/results.md, "Pose supervision"), not a
// speed. Run: build/bench/bench_pose_head_error --model FILE [--checkpoint FILE] --cache DIR
//                                        [--threads N] [--json OUT]

#include <torch/torch.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"

namespace {

using namespace digfleet;
using namespace digfleet::perception;
namespace fs = std::filesystem;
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

// Summed errors of one group of clips, per keypoint: in crop half-widths, in image pixels, and
// of the motion (crop half-widths).
struct Sums {
  torch::Tensor error = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor error_px = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor coordinates = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion_error = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  torch::Tensor motion_coordinates = torch::zeros({kPoseKeypointCount}, torch::kDouble);
  int clips = 0;

  void add(const model::KeypointErrorSums& s, double pixels_per_unit) {
    error += s.error;
    error_px += s.error * pixels_per_unit;
    coordinates += s.coordinates;
    motion_error += s.motion_error;
    motion += s.motion;
    motion_coordinates += s.motion_coordinates;
    ++clips;
  }
};

double ratio(const torch::Tensor& a, const torch::Tensor& b, const std::vector<int>& keys) {
  double num = 0, den = 0;
  for (const int k : keys) {
    num += a[k].item<double>();
    den += b[k].item<double>();
  }
  return den > 0 ? num / den : 0.0;
}

json group_json(const Sums& s, const std::vector<int>& keys) {
  return {{"clips", s.clips},
          {"error", ratio(s.error, s.coordinates, keys)},
          {"error_px", ratio(s.error_px, s.coordinates, keys)},
          {"motion", ratio(s.motion, s.motion_coordinates, keys)},
          {"motion_error", ratio(s.motion_error, s.motion_coordinates, keys)}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Where a trained pose head's keypoint error lies"};
  std::string model_path, checkpoint_path, cache_dir, json_path;
  int threads = 2;
  app.add_option("--model", model_path, "The model file (digfleet train --out)")->required();
  app.add_option("--checkpoint", checkpoint_path,
                 "A training checkpoint with pose supervision's head (default: the model's own "
                 "pose stream)");
  app.add_option("--cache", cache_dir, "A cache made with digfleet preprocess --poses")->required();
  app.add_option("--threads", threads, "Torch threads")->check(CLI::PositiveNumber);
  app.add_option("--json", json_path, "Write the results here");
  CLI11_PARSE(app, argc, argv);
  torch::set_num_threads(threads);

  auto loaded = GestureModel::load(model_path);
  if (!loaded) {
    std::fprintf(stderr, "--model %s\n", loaded.error().message.c_str());
    return 1;
  }
  GestureModel& gesture_model = *loaded;
  const ModelConfig& config = gesture_model.config();
  model::Classifier& net = gesture_model.impl().net;
  net->eval();
  model::PoseHead head = nullptr;
  // The checkpoint's head: what it reads and how deep it is, from the training's configuration.
  model::PoseHeadInput head_input = model::PoseHeadInput::kDada;
  int head_layers = 1;
  if (!checkpoint_path.empty()) {
    try {
      torch::serialize::InputArchive archive, pose_archive;
      archive.load_from(checkpoint_path);
      c10::IValue state;
      archive.read("state", state);
      const json trained = json::parse(state.toStringRef())["config"];
      const std::string reads = trained.value("pose_head_features", "dada");
      const auto input = model::pose_head_input(reads);
      if (!input) throw std::runtime_error("pose_head_features \"" + reads + "\" is unknown");
      head_input = *input;
      head_layers = trained.value("pose_head_layers", 1);
      head = model::make_pose_head(head_input, model::to_options(config), kPoseKeypointCount,
                                   head_layers);
      archive.read("pose_head", pose_archive);
      head->load(pose_archive);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "--checkpoint %s: no pose head in it (%s)\n", checkpoint_path.c_str(),
                   e.what());
      return 1;
    }
    head->eval();
  } else if (!config.pose_stream) {
    std::fprintf(stderr, "--model %s: no pose stream; give --checkpoint with a pose head\n",
                 model_path.c_str());
    return 1;
  }

  std::vector<fs::path> entries;
  std::ifstream index(fs::path(cache_dir) / "index.jsonl");
  if (!index) {
    std::fprintf(stderr, "--cache %s: no index.jsonl\n", cache_dir.c_str());
    return 1;
  }
  int number = 0;
  for (std::string line; std::getline(index, line);) {
    ++number;
    if (line.empty()) continue;
    try {
      const json e = json::parse(line);
      if (e.value("nobody", false)) continue;
      entries.push_back(fs::path(cache_dir) / e.at("file").get<std::string>());
    } catch (const json::exception& e) {
      std::fprintf(stderr, "%s/index.jsonl:%d: %s\n", cache_dir.c_str(), number, e.what());
      return 1;
    }
  }
  if (entries.empty()) {
    std::fprintf(stderr, "--cache %s: no clips in index.jsonl\n", cache_dir.c_str());
    return 1;
  }

  Sums all;
  std::vector<Sums> bands(kBandEdgesM.size() - 1);
  torch::NoGradGuard no_grad;
  for (const fs::path& file : entries) {
    auto clip = read_cached_clip(file);
    if (!clip) {
      std::fprintf(stderr, "%s\n", clip.error().message.c_str());
      return 1;
    }
    if (clip->keypoint_count != kPoseKeypointCount || clip->tensor.frames != config.frames) {
      std::fprintf(stderr, "%s: %d keypoints in %d frames; wanted %d in the model's %d\n",
                   file.c_str(), clip->keypoint_count, clip->tensor.frames, int{kPoseKeypointCount},
                   config.frames);
      return 1;
    }
    auto batch = model::stack_clips({clip->tensor}, config);
    if (!batch) {
      std::fprintf(stderr, "%s: %s\n", file.c_str(), batch.error().message.c_str());
      return 1;
    }
    const auto out = net->forward(*batch);
    const auto predicted =
        head ? head->forward(model::pose_head_source(head_input, out, *batch)) : out.keypoints;
    const auto truth = torch::from_blob(clip->keypoints.data(),
                                        {1, config.frames, kPoseKeypointCount, 2}, torch::kFloat);
    const auto sums = model::keypoint_error_sums(predicted, truth);
    // Image pixels per crop half-width, about: the cache keeps no squares, and the person fills
    // about 85 % of the crop's height (CropConfig::user_to_image_ratio 10), a 1.7 m person
    // focal * 1.7 / d pixels tall. An extended arm widens the box and the crop past this.
    const double person_px = kFocalPx * kPersonHeightM / std::max(clip->distance_m, 0.5);
    const double half_width_px = person_px / 0.85 / 2;
    all.add(sums, half_width_px);
    for (std::size_t b = 0; b + 1 < kBandEdgesM.size(); ++b) {
      if (clip->distance_m >= kBandEdgesM[b] && clip->distance_m < kBandEdgesM[b + 1]) {
        bands[b].add(sums, half_width_px);
      }
    }
  }

  std::vector<int> every(kPoseKeypointCount), arm(kArm.begin(), kArm.end());
  for (int k = 0; k < kPoseKeypointCount; ++k) every[static_cast<std::size_t>(k)] = k;
  json report = {{"model", model_path},
                 {"checkpoint", checkpoint_path},
                 {"head_reads", checkpoint_path.empty()                       ? "pose stream"
                                : head_input == model::PoseHeadInput::kStem   ? "stem"
                                : head_input == model::PoseHeadInput::kPixels ? "pixels"
                                                                              : "dada"},
                 {"head_layers", head_layers},
                 {"cache", cache_dir},
                 {"all_keypoints", group_json(all, every)},
                 {"arm", group_json(all, arm)}};
  std::printf("%d clips of %s\n", all.clips, cache_dir.c_str());
  std::printf("%-12s %10s %10s %10s %12s\n", "keypoint", "error", "~image px", "motion",
              "motion err");
  for (int k = 0; k < kPoseKeypointCount; ++k) {
    const json g = group_json(all, {k});
    report["keypoints"][kKeypointNames[static_cast<std::size_t>(k)]] = g;
    std::printf("%-12s %10.4f %10.2f %10.4f %12.4f\n", kKeypointNames[static_cast<std::size_t>(k)],
                g["error"].get<double>(), g["error_px"].get<double>(), g["motion"].get<double>(),
                g["motion_error"].get<double>());
  }
  std::printf("%-12s %10s %10s %10s %12s %10s\n", "band (m)", "all", "arm", "~arm px", "arm motion",
              "motion err");
  for (std::size_t b = 0; b + 1 < kBandEdgesM.size(); ++b) {
    if (bands[b].clips == 0) continue;
    char name[32];
    if (b + 2 == kBandEdgesM.size()) {
      std::snprintf(name, sizeof(name), "%g+", kBandEdgesM[b]);
    } else {
      std::snprintf(name, sizeof(name), "%g-%g", kBandEdgesM[b], kBandEdgesM[b + 1]);
    }
    const json g = group_json(bands[b], arm);
    report["arm_by_distance"][name] = g;
    report["all_by_distance"][name] = group_json(bands[b], every);
    std::printf("%-12s %10.4f %10.4f %10.2f %10.4f %12.4f\n", name,
                report["all_by_distance"][name]["error"].get<double>(), g["error"].get<double>(),
                g["error_px"].get<double>(), g["motion"].get<double>(),
                g["motion_error"].get<double>());
  }
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << report.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "--json %s: cannot write\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
