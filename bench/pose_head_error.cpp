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
#include "json_report.hpp"
#include "keypoint_report.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"

namespace {

using namespace digfleet;
using namespace digfleet::perception;
namespace fs = std::filesystem;
using nlohmann::json;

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

  auto index = read_cache_index(cache_dir);
  if (!index || index->empty()) {
    std::fprintf(stderr, "--cache %s: %s\n", cache_dir.c_str(),
                 index ? "no clips in index.jsonl" : index.error().message.c_str());
    return 1;
  }

  bench::KeypointReport errors;
  torch::NoGradGuard no_grad;
  for (const CacheIndexEntry& entry : *index) {
    const fs::path& file = entry.file;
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
    errors.add(predicted, truth, clip->distance_m);
  }

  json report = {{"model", model_path},
                 {"checkpoint", checkpoint_path},
                 {"head_reads", checkpoint_path.empty()                       ? "pose stream"
                                : head_input == model::PoseHeadInput::kStem   ? "stem"
                                : head_input == model::PoseHeadInput::kPixels ? "pixels"
                                                                              : "dada"},
                 {"head_layers", head_layers},
                 {"cache", cache_dir}};
  std::printf("%zu clips of %s\n", index->size(), cache_dir.c_str());
  report.update(errors.report());
  return bench::write_json_report(json_path, report) ? 0 : 1;
}
