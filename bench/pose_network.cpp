// A pose network on the clips' pixels, then the pose oracle's temporal network on the keypoints it
// reads: the two-stage recognizer that the pose oracle and the pose heads' errors point to
// (docs/results.md, "Where the pose head's error lies"). An experiment for issue 4, not a speed.
//
// Stage 1, the pose network: every tensor frame of a cache made with `digfleet preprocess
// --poses` (RGB, flow and depth at S x S) through a small U-Net of 2-D convolutions (S/2, S/4 and
// S/8, back up to S/2 with skip connections), one heatmap per keypoint at S/2, a soft arg-max to
// coordinates, the L1 error to the generator's keypoints in the crop (pose_loss), with the
// training's augmentations (augment_batch moves and mirrors the keypoints with the pixels).
// Stage 2, the temporal network: the pose stream of DiG-Net's pose variant (the oracle's three
// temporal convolutions, mean and max pooling, cosine prototypes) on the keypoints the pose
// network reads from each clip's frames, cross-entropy on the scaled cosines, mirrored clips and
// Gaussian jitter as augmentations, the most accurate validation epoch kept. The same temporal
// network on the truth's keypoints in the crops is the reference: what the crops' coordinates
// allow. With --model, a DiG-Net model on the same clips (one view each, the cache's tensors),
// alone and with its class probabilities averaged with the pose route's. The stages are the
// library's (model/pose_route_training.hpp), as `digfleet train` runs them for the pose route,
// with PoseRouteTraining's defaults; runs before 2026-12-25's fix of stage 2's mirror (figures
// in docs/pose-network/) mirrored every clip's x.
//
// Run: build/bench/bench_pose_network --train DIR --val DIR [--test DIR] [--epochs N]
//        [--frames-per-clip N] [--width C] [--temporal-epochs N] [--max-clips N] [--threads N]
//        [--seed N] [--save FILE | --load FILE] [--model DIGNET] [--json OUT]

#include <torch/torch.h>
#include <CLI/CLI.hpp>

#include <chrono>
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
#include "model/augment.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"
#include "model/pose_route_training.hpp"

namespace {

using namespace digfleet;
using namespace digfleet::perception;
namespace fs = std::filesystem;
namespace nn = torch::nn;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kCosineScale = 16;  // the temporal network's logits: scale times cosine

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A cache's clips in memory (model::PosedClipSet: tensors as float16, keypoints in the crops)
// with their ground-truth distances (N, metres).
struct PosedClips : model::PosedClipSet {
  torch::Tensor distance;
};

Result<PosedClips> load_posed_clips(const fs::path& cache, int max_clips) {
  auto index = read_cache_index(cache);
  if (!index) return index.error();
  if (max_clips > 0 && static_cast<int>(index->size()) > max_clips) index->resize(max_clips);
  if (index->empty()) return Error{cache.string() + ": no clips in index.jsonl"};
  const int64_t n = static_cast<int64_t>(index->size());
  PosedClips set;
  set.labels = torch::empty({n}, torch::kLong);
  set.distance = torch::empty({n}, torch::kDouble);
  for (int64_t i = 0; i < n; ++i) {
    const fs::path& file = (*index)[static_cast<std::size_t>(i)].file;
    auto clip = read_cached_clip(file);
    if (!clip) return clip.error();
    const ClipTensor& t = clip->tensor;
    if (clip->keypoint_count != kPoseKeypointCount) {
      return Error{file.string() + ": " + std::to_string(clip->keypoint_count) +
                   " keypoints; make the cache with digfleet preprocess --poses"};
    }
    if (i == 0) {
      set.clips = torch::empty({n, t.frames, ClipTensor::kChannels, t.size, t.size}, torch::kHalf);
      set.keypoints = torch::empty({n, t.frames, kPoseKeypointCount, 2});
    } else if (t.frames != set.clips.size(1) || t.size != set.clips.size(3)) {
      return Error{file.string() + ": " + std::to_string(t.frames) + " frames of " +
                   std::to_string(t.size) + " px; the cache's first clip has " +
                   std::to_string(set.clips.size(1)) + " of " + std::to_string(set.clips.size(3))};
    }
    if (clip->label_id < 0 || clip->label_id >= kClassCount) {
      return Error{file.string() + ": label " + std::to_string(clip->label_id) + " out of range"};
    }
    set.clips[i].copy_(torch::from_blob(const_cast<float*>(t.data.data()),
                                        {t.frames, ClipTensor::kChannels, t.size, t.size})
                           .to(torch::kHalf));
    set.keypoints[i].copy_(
        torch::from_blob(clip->keypoints.data(), {t.frames, kPoseKeypointCount, 2}));
    set.labels[i] = clip->label_id;
    set.distance[i] = clip->distance_m;
  }
  return set;
}

// Accuracy of class probabilities (N, classes) overall and by 5 m band of the clips' distance.
json accuracy_json(const torch::Tensor& probabilities, const PosedClips& set) {
  const auto right = probabilities.argmax(1).eq(set.labels).to(torch::kDouble);
  json out = {{"clips", set.size()}, {"accuracy", right.mean().item<double>()}};
  for (int band = 0; band * 5 < 50; ++band) {
    const auto in = (set.distance >= band * 5) & (set.distance < band * 5 + 5);
    const int64_t count = in.sum().item<int64_t>();
    if (count == 0) continue;
    const std::string name = std::to_string(band * 5) + "-" + std::to_string(band * 5 + 5);
    out["by_distance"][name] = {{"clips", count},
                                {"accuracy", right.masked_select(in).mean().item<double>()}};
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A pose network on the clips' pixels and a temporal network on what it reads"};
  std::string train_dir, val_dir, test_dir, json_path, save_path, load_path, model_path;
  PoseRouteTraining options;
  int width = 32, max_clips = 0, threads = 2, seed = 1;
  app.add_option("--train", train_dir, "Training cache made with preprocess --poses")->required();
  app.add_option("--val", val_dir, "Validation cache made with preprocess --poses")->required();
  app.add_option("--test", test_dir, "Test cache made with preprocess --poses");
  app.add_option("--epochs", options.pose_epochs, "Pose network epochs")
      ->check(CLI::PositiveNumber);
  app.add_option("--frames-per-clip", options.frames_per_clip, "Frames of each clip in a step")
      ->check(CLI::PositiveNumber);
  app.add_option("--width", width, "Pose network channels at S/2 (twice at S/4, 4 times at S/8)")
      ->check(CLI::Range(4, 256));
  app.add_option("--temporal-epochs", options.temporal_epochs, "Temporal network epochs")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-clips", max_clips, "Only the training cache's first clips (0: all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "Torch threads")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Torch's seed");
  app.add_option("--save", save_path, "Write the trained pose network here");
  app.add_option("--load", load_path,
                 "Read a pose network written by --save (of the same --width) instead of "
                 "training one");
  app.add_option("--model", model_path,
                 "A DiG-Net model file: its accuracy on the same clips, and averaged with the "
                 "pose route's");
  app.add_option("--json", json_path, "Write the results here");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress as it comes, into a log file too
  torch::set_num_threads(threads);
  torch::manual_seed(seed);

  const auto load = [&](const std::string& dir, const char* flag, int most) -> PosedClips {
    auto set = load_posed_clips(dir, most);
    if (!set) {
      std::fprintf(stderr, "%s %s\n", flag, set.error().message.c_str());
      std::exit(1);
    }
    return *set;
  };
  const auto loading = Clock::now();
  const PosedClips train = load(train_dir, "--train", max_clips);
  const PosedClips val = load(val_dir, "--val", 0);
  const PosedClips test = test_dir.empty() ? PosedClips{} : load(test_dir, "--test", 0);
  if (options.frames_per_clip > train.clips.size(1)) {
    std::fprintf(stderr, "--frames-per-clip %d: the clips have %ld frames\n",
                 options.frames_per_clip, static_cast<long>(train.clips.size(1)));
    return 1;
  }
  std::printf("%ld training, %ld validation, %ld test clips loaded in %.0f s\n",
              static_cast<long>(train.size()), static_cast<long>(val.size()),
              static_cast<long>(test.size()), seconds_since(loading));

  model::PoseNetwork net(ClipTensor::kChannels, width, kPoseKeypointCount);
  int64_t parameters = 0;
  for (const auto& p : net->parameters()) parameters += p.numel();
  const auto training = Clock::now();
  json report = {{"train", train_dir},
                 {"val", val_dir},
                 {"test", test_dir},
                 {"width", width},
                 {"parameters", parameters},
                 {"epochs", options.pose_epochs},
                 {"frames_per_clip", options.frames_per_clip},
                 {"seed", seed},
                 {"threads", threads}};
  if (load_path.empty()) {
    json epochs = json::array();
    const auto print = [&epochs](const PoseEpochReport& e) {
      std::printf("pose epoch %d: train error %.4f, val error %.4f crop half-widths, %.0f s\n",
                  e.epoch, e.train_error, e.val_error, e.seconds);
      epochs.push_back({{"epoch", e.epoch},
                        {"train_error", e.train_error},
                        {"val_error", e.val_error},
                        {"seconds", e.seconds}});
    };
    model::train_pose_network(net, train, val, options, AugmentConfig{}, {}, print);
    report["pose_epochs"] = epochs;
    report["pose_training_seconds"] = seconds_since(training);
  } else {
    if (Status loaded = model::load_pose_network(net, load_path); !loaded) {
      std::fprintf(stderr, "--load %s\n", loaded.error().message.c_str());
      return 1;
    }
    report["loaded"] = load_path;
  }
  if (!save_path.empty()) torch::save(net, save_path);

  const auto reading = Clock::now();
  const auto train_read = model::read_keypoints(net, train.clips);
  const auto val_read = model::read_keypoints(net, val.clips);
  const auto test_read = test.size() > 0 ? model::read_keypoints(net, test.clips) : torch::Tensor{};
  report["reading_seconds"] = seconds_since(reading);
  std::printf("The pose network's keypoints on the validation clips:\n");
  bench::KeypointReport errors;
  for (int64_t i = 0; i < val.size(); ++i) {
    errors.add(val_read.narrow(0, i, 1), val.keypoints.narrow(0, i, 1),
               val.distance[i].item<double>());
  }
  report["val_pose_error"] = errors.report();

  // The temporal network on what the pose network reads, and on the truth as the reference.
  std::pair<torch::Tensor, torch::Tensor> pose_probabilities;  // val, test
  for (const bool on_truth : {false, true}) {
    const auto start = Clock::now();
    model::PoseStream temporal(kPoseKeypointCount, 64, kClassCount, 0.2);
    const auto& val_keypoints = on_truth ? val.keypoints : val_read;
    const auto& test_keypoints = on_truth ? test.keypoints : test_read;
    const auto result = model::train_temporal_network(
        temporal, on_truth ? train.keypoints : train_read, train.labels, val_keypoints, val.labels,
        options, kCosineScale, static_cast<std::uint64_t>(seed), {});
    const auto val_probabilities =
        model::class_probabilities(temporal, val_keypoints, kCosineScale);
    const auto test_probabilities =
        test.size() > 0 ? model::class_probabilities(temporal, test_keypoints, kCosineScale)
                        : torch::Tensor{};
    json record = {{"best_val_accuracy", result.best_val_accuracy},
                   {"best_epoch", result.best_epoch}};
    record["seconds"] = seconds_since(start);
    record["val"] = accuracy_json(val_probabilities, val);
    if (test.size() > 0) record["test"] = accuracy_json(test_probabilities, test);
    if (!on_truth) pose_probabilities = {val_probabilities, test_probabilities};
    const char* name = on_truth ? "temporal_on_truth" : "temporal_on_pose_network";
    std::printf("%s: best val %.1f %% (epoch %d)", name,
                100 * record["best_val_accuracy"].get<double>(), record["best_epoch"].get<int>());
    if (test.size() > 0)
      std::printf(", test %.1f %%", 100 * record["test"]["accuracy"].get<double>());
    std::printf(", %.0f s\n", record["seconds"].get<double>());
    report[name] = record;
  }
  if (!model_path.empty()) {
    // DiG-Net on the same clips (one view each), alone and averaged with the pose route.
    auto dignet = GestureModel::load(model_path);
    if (!dignet) {
      std::fprintf(stderr, "--model %s\n", dignet.error().message.c_str());
      return 1;
    }
    const auto probabilities = [&](const PosedClips& set) {
      torch::NoGradGuard no_grad;
      model::Classifier& net = dignet->impl().net;
      net->eval();
      std::vector<torch::Tensor> parts;
      for (int64_t i = 0; i < set.size(); i += 32) {
        const int64_t n = std::min<int64_t>(32, set.size() - i);
        // A cache of more frames than the model takes: each segment's middle frame, as in
        // training's validation.
        const auto clips = model::sampled_frames(set.clips.narrow(0, i, n).to(torch::kFloat),
                                                 dignet->config().frames, false);
        const auto out = net->forward(clips);
        parts.push_back((out.cosine * dignet->config().cosine_scale).softmax(1));
      }
      return torch::cat(parts);
    };
    const std::vector<std::pair<const char*, const PosedClips*>> splits = {{"val", &val},
                                                                           {"test", &test}};
    for (const auto& [name, set] : splits) {
      if (set->size() == 0) continue;
      const auto alone = probabilities(*set);
      const auto& pose_route =
          name == std::string("val") ? pose_probabilities.first : pose_probabilities.second;
      report["dignet"][name] = accuracy_json(alone, *set);
      report["dignet_and_pose_network"][name] = accuracy_json((alone + pose_route) / 2, *set);
      std::printf("%s: DiG-Net %.1f %%, DiG-Net and the pose route averaged %.1f %%\n", name,
                  100 * report["dignet"][name]["accuracy"].get<double>(),
                  100 * report["dignet_and_pose_network"][name]["accuracy"].get<double>());
    }
    report["model"] = model_path;
  }
  return bench::write_json_report(json_path, report) ? 0 : 1;
}
