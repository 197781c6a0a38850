// bench_pose_ceiling: how accurate could a recognizer be that saw the performer's pose perfectly?
//
// Trains a small temporal network on the generator's ground-truth 2-D keypoints
// (digfleet/synth/frame_pose.hpp) of the training split and tests it on the test splits, with
// the pipeline's 8 frames spread over the clip or all 84, and keypoints moved by a pose error of
// a few image pixels (a pose estimator's error at the camera's resolution). It measures what the
// generated gestures allow, not a deployable recognizer: no real video comes with its poses.
//
//   bench_pose_ceiling --frames 8,84 --noise-px 0,1,2 --json pose-ceiling.json
//
// Clips are planned, not rendered (dataset_clip_request gives the very clips `digfleet synth`
// writes with the same seeds), so the splits of `make dignet` and `make dignet-eval` need no
// files here.

#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "digfleet/synth/dataset.hpp"
#include "digfleet/synth/frame_pose.hpp"

namespace {

using namespace digfleet;

constexpr int kClasses = synth::kGestureCount;
constexpr int kHandShapes = 6;  // synth::HandShape's values
constexpr std::array<double, 7> kBandEdgesM = {0, 5, 10, 15, 20, 25, 30};

struct SplitSpec {
  std::string name;
  std::uint64_t seed = 0;
  int clips = 0;
  synth::Split split = synth::Split::kTrain;
  double min_distance_m = 2.0;
  double max_distance_m = 30.0;
};

// Every clip's poses over all its frames, in pixels, as tensors.
struct PoseSet {
  torch::Tensor keypoints_px;  // [N, T, K, 2] float
  torch::Tensor height_px;     // [N, T] float: the person's projected height
  torch::Tensor hand_shapes;   // [N, T, 2] long
  torch::Tensor labels;        // [N] long
  std::vector<double> distances_m;
  std::vector<int> performers;
};

PoseSet plan_poses(const SplitSpec& spec, const synth::MocapLibrary* mocap) {
  synth::DatasetOptions options;
  options.seed = spec.seed;
  options.clips = spec.clips;
  options.split = spec.split;
  options.min_distance_m = spec.min_distance_m;
  options.max_distance_m = spec.max_distance_m;
  const int frames = options.frames;
  PoseSet set;
  set.keypoints_px = torch::empty({spec.clips, frames, kPoseKeypointCount, 2});
  set.height_px = torch::empty({spec.clips, frames});
  set.hand_shapes = torch::empty({spec.clips, frames, 2}, torch::kLong);
  set.labels = torch::empty({spec.clips}, torch::kLong);
  auto keypoints = set.keypoints_px.accessor<float, 4>();
  auto heights = set.height_px.accessor<float, 2>();
  auto hands = set.hand_shapes.accessor<std::int64_t, 3>();
  for (int i = 0; i < spec.clips; ++i) {
    auto plan = synth::plan_clip(synth::dataset_clip_request(options, i), mocap);
    if (!plan) {
      std::fprintf(stderr, "bench_pose_ceiling: %s clip %d: %s\n", spec.name.c_str(), i,
                   plan.error().message.c_str());
      std::exit(1);
    }
    for (int f = 0; f < frames; ++f) {
      const synth::FramePose pose = synth::clip_frame_pose(*plan, f);
      for (int k = 0; k < kPoseKeypointCount; ++k) {
        keypoints[i][f][k][0] = static_cast<float>(pose.keypoints_px[k].x());
        keypoints[i][f][k][1] = static_cast<float>(pose.keypoints_px[k].y());
      }
      heights[i][f] = static_cast<float>(pose.person_height_px);
      for (int s = 0; s < 2; ++s) hands[i][f][s] = static_cast<int>(pose.hand_shapes[s]);
    }
    set.labels[i] = plan->label_id;
    set.distances_m.push_back(plan->distance_m);
    set.performers.push_back(plan->actor.traits.id);
  }
  return set;
}

// A mirrored image swaps the body's sides: keypoint k becomes mirrored_keypoint(k).
std::vector<std::int64_t> mirrored_keypoint_order() {
  std::vector<std::int64_t> order(kPoseKeypointCount);
  for (int k = 0; k < kPoseKeypointCount; ++k) order[k] = mirrored_keypoint(k);
  return order;
}

struct FeatureOptions {
  int frames = 8;            // frames the network sees, spread over the clip
  double noise_px = 0.0;     // pose error: Gaussian, per keypoint and frame (image pixels)
  bool hand_shapes = false;  // a perfect hand-shape classifier's answer as well
};

int feature_count(const FeatureOptions& o) {
  return kPoseKeypointCount * 2 + 2 + (o.hand_shapes ? 2 * kHandShapes : 0);
}

// Frame indices of `frames` spread over `total`: frame i at (i + offset) * total / frames, with
// offset in [0, 1) (0.5 in the middle of each span).
torch::Tensor spread_frames(int frames, int total, const torch::Tensor& offsets) {
  const auto i = torch::arange(frames, torch::kFloat).unsqueeze(0);
  return ((i + offsets.unsqueeze(1)) * (static_cast<float>(total) / frames))
      .floor()
      .clamp(0, total - 1)
      .to(torch::kLong);
}

// Network input [B, F, frames] of clips `index`: keypoints relative to the pelvis in person
// heights, the pelvis's path from its first position, and optionally the hand shapes.
torch::Tensor features(const PoseSet& set, const torch::Tensor& index, const FeatureOptions& o,
                       bool training, torch::Generator& generator) {
  const int total = static_cast<int>(set.keypoints_px.size(1));
  const auto batch = index.size(0);
  const torch::Tensor offsets =
      training ? torch::rand({batch}, generator) : torch::full({batch}, 0.5f);
  const torch::Tensor frames = spread_frames(o.frames, total, offsets);  // [B, n]
  const auto rows = index.unsqueeze(1).expand({batch, o.frames});
  torch::Tensor keypoints = set.keypoints_px.index({rows, frames});  // [B, n, K, 2]
  torch::Tensor height = set.height_px.index({rows, frames});        // [B, n]
  torch::Tensor hands = set.hand_shapes.index({rows, frames});       // [B, n, 2]
  if (o.noise_px > 0) {
    keypoints = keypoints + o.noise_px * torch::randn(keypoints.sizes(), generator);
  }
  if (training) {
    // The paper's scale augmentation on the box, and mirrored images (half of them).
    height = height * (0.9 + 0.2 * torch::rand({batch, 1}, generator));
  }
  const auto pelvis = keypoints.select(2, kPosePelvis);  // [B, n, 2]
  const auto unit = height.unsqueeze(-1);
  torch::Tensor body = (keypoints - pelvis.unsqueeze(2)) / unit.unsqueeze(-1);
  torch::Tensor path = (pelvis - pelvis.select(1, 0).unsqueeze(1)) / unit;
  std::vector<torch::Tensor> parts = {body.flatten(2), path};
  if (o.hand_shapes) {
    parts.push_back(torch::one_hot(hands, kHandShapes).flatten(2).to(torch::kFloat));
  }
  return torch::cat(parts, 2).permute({0, 2, 1}).contiguous();
}

// Mirrors a batch of features and labels: x negated, sides swapped, move-left and -right swapped.
void mirror(torch::Tensor& x, torch::Tensor& labels, const torch::Tensor& which,
            const FeatureOptions& o) {
  static const auto order = torch::tensor(mirrored_keypoint_order());
  const int k2 = kPoseKeypointCount * 2;
  auto body = x.slice(1, 0, k2).reshape({x.size(0), kPoseKeypointCount, 2, x.size(2)});
  auto flipped = body.index_select(1, order).clone();
  flipped.select(2, 0).neg_();
  auto path = x.slice(1, k2, k2 + 2).clone();
  path.select(1, 0).neg_();
  std::vector<torch::Tensor> parts = {flipped.reshape({x.size(0), k2, x.size(2)}), path};
  if (o.hand_shapes) {
    auto hands = x.slice(1, k2 + 2).reshape({x.size(0), 2, kHandShapes, x.size(2)});
    parts.push_back(hands.flip({1}).reshape({x.size(0), 2 * kHandShapes, x.size(2)}));
  }
  const auto mirrored_x = torch::cat(parts, 1);
  auto mirrored_labels = labels.clone();
  const auto right = labels == static_cast<int>(synth::Gesture::kMoveRight);
  const auto left = labels == static_cast<int>(synth::Gesture::kMoveLeft);
  mirrored_labels.masked_fill_(right, static_cast<int>(synth::Gesture::kMoveLeft));
  mirrored_labels.masked_fill_(left, static_cast<int>(synth::Gesture::kMoveRight));
  x = torch::where(which.view({-1, 1, 1}), mirrored_x, x);
  labels = torch::where(which, mirrored_labels, labels);
}

// Three temporal convolutions, mean and max pooled over time, then a linear classifier.
struct PoseNetImpl : torch::nn::Module {
  PoseNetImpl(int features, int frames, int width = 128) {
    const int kernel = frames >= 32 ? 5 : 3;
    const int stride = frames >= 32 ? 2 : 1;
    layers = register_module("layers", torch::nn::Sequential());
    const std::array<std::pair<int, int>, 3> shapes = {
        {{features, 1}, {width, stride}, {width, stride}}};
    for (const auto& [in, s] : shapes) {
      layers->push_back(torch::nn::Conv1d(
          torch::nn::Conv1dOptions(in, width, kernel).padding(kernel / 2).stride(s).bias(false)));
      layers->push_back(torch::nn::BatchNorm1d(width));
      layers->push_back(torch::nn::ReLU());
    }
    dropout = register_module("dropout", torch::nn::Dropout(0.2));
    head = register_module("head", torch::nn::Linear(2 * width, kClasses));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto h = layers->forward(x);
    return head->forward(dropout->forward(torch::cat({h.mean(2), std::get<0>(h.max(2))}, 1)));
  }
  torch::nn::Sequential layers{nullptr};
  torch::nn::Dropout dropout{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(PoseNet);

torch::Tensor predict(PoseNet& net, const PoseSet& set, const FeatureOptions& o,
                      std::uint64_t noise_seed) {
  torch::NoGradGuard no_grad;
  net->eval();
  auto generator = at::detail::createCPUGenerator(noise_seed);
  const auto n = set.labels.size(0);
  std::vector<torch::Tensor> out;
  for (std::int64_t start = 0; start < n; start += 256) {
    const auto index = torch::arange(start, std::min<std::int64_t>(n, start + 256));
    out.push_back(net->forward(features(set, index, o, false, generator)).argmax(1));
  }
  return torch::cat(out);
}

double accuracy(const torch::Tensor& predicted, const torch::Tensor& labels) {
  return predicted.eq(labels).to(torch::kDouble).mean().item<double>();
}

nlohmann::json band_accuracy(const torch::Tensor& predicted, const PoseSet& set) {
  nlohmann::json bands = nlohmann::json::object();
  const auto right = predicted.eq(set.labels);
  for (std::size_t b = 0; b + 1 < kBandEdgesM.size(); ++b) {
    int count = 0, correct = 0;
    for (std::size_t i = 0; i < set.distances_m.size(); ++i) {
      if (set.distances_m[i] < kBandEdgesM[b] || set.distances_m[i] >= kBandEdgesM[b + 1]) continue;
      ++count;
      correct += right[static_cast<std::int64_t>(i)].item<bool>() ? 1 : 0;
    }
    if (count == 0) continue;
    char name[32];
    std::snprintf(name, sizeof(name), "%g-%g", kBandEdgesM[b], kBandEdgesM[b + 1]);
    bands[name] = {{"accuracy", static_cast<double>(correct) / count}, {"clips", count}};
  }
  return bands;
}

struct TrainOptions {
  int epochs = 40;
  int batch = 64;
  double learning_rate = 2e-3;
  std::uint64_t seed = 1;
};

struct Outcome {
  int best_epoch = 0;
  double val_accuracy = 0;
  std::vector<torch::Tensor> test_predictions;  // the best epoch's, one per test split
  double seconds = 0;
};

Outcome train_and_test(const PoseSet& train, const PoseSet& val, const std::vector<PoseSet>& tests,
                       const FeatureOptions& o, const TrainOptions& t) {
  const auto start = std::chrono::steady_clock::now();
  torch::manual_seed(t.seed);
  auto generator = at::detail::createCPUGenerator(t.seed);
  PoseNet net(feature_count(o), o.frames);
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(t.learning_rate).weight_decay(1e-4));
  const auto n = train.labels.size(0);
  const std::int64_t steps_per_epoch = (n + t.batch - 1) / t.batch;
  const double total_steps = static_cast<double>(steps_per_epoch * t.epochs);
  std::int64_t step = 0;
  Outcome best;
  for (int epoch = 1; epoch <= t.epochs; ++epoch) {
    net->train();
    const auto order = torch::randperm(n, generator);
    for (std::int64_t s = 0; s < steps_per_epoch; ++s, ++step) {
      const double lr = t.learning_rate * 0.5 * (1 + std::cos(M_PI * step / total_steps));
      for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
      const auto index = order.slice(0, s * t.batch, std::min(n, (s + 1) * t.batch));
      auto x = features(train, index, o, true, generator);
      auto labels = train.labels.index({index});
      mirror(x, labels, torch::rand({index.size(0)}, generator) < 0.5, o);
      optimizer.zero_grad();
      const auto loss = torch::nn::functional::cross_entropy(net->forward(x), labels);
      loss.backward();
      optimizer.step();
    }
    const double val_accuracy = accuracy(predict(net, val, o, 7), val.labels);
    if (val_accuracy > best.val_accuracy || epoch == 1) {
      best.val_accuracy = val_accuracy;
      best.best_epoch = epoch;
      best.test_predictions.clear();
      for (std::size_t i = 0; i < tests.size(); ++i) {
        best.test_predictions.push_back(predict(net, tests[i], o, 11 + i));
      }
    }
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The accuracy that ground-truth 2-D poses of the generated clips allow"};
  std::vector<int> frames = {8, 84};
  std::vector<double> noise_px = {0.0, 1.0, 2.0};
  bool hand_shapes = false;
  TrainOptions train_options;
  int threads = 2;
  std::string json_path;
  std::string mocap_dir = DIGFLEET_DEFAULT_MOCAP_DIR;
  SplitSpec train{"train", 1001, 5000, synth::Split::kTrain};
  SplitSpec val{"val", 1002, 500, synth::Split::kVal};
  SplitSpec test{"test", 1003, 458, synth::Split::kTest};
  SplitSpec far{"test-far", 1004, 200, synth::Split::kTest, 30.0, 50.0};
  app.add_option("--frames", frames, "Frames the network sees, spread over the 84 (a list)")
      ->delimiter(',')
      ->check(CLI::Range(1, 84));
  app.add_option("--noise-px", noise_px, "Pose errors to try (image pixels, a list)")
      ->delimiter(',')
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--hand-shapes", hand_shapes, "Give the network each hand's true shape as well");
  app.add_option("--epochs", train_options.epochs, "Training epochs")->check(CLI::PositiveNumber);
  app.add_option("--seed", train_options.seed, "Training seed");
  app.add_option("--train-clips", train.clips, "Training clips (seed 1001)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "Torch threads")->check(CLI::PositiveNumber);
  app.add_option("--mocap", mocap_dir, "BVH walking captures for null clips, as `digfleet synth`");
  app.add_option("--json", json_path, "Write the results here");
  CLI11_PARSE(app, argc, argv);
  torch::set_num_threads(threads);

  auto mocap = synth::MocapLibrary::load(mocap_dir);
  if (!mocap) {
    std::fprintf(stderr, "bench_pose_ceiling: --mocap %s: %s\n", mocap_dir.c_str(),
                 mocap.error().message.c_str());
    return 1;
  }
  auto planned = std::chrono::steady_clock::now();
  const PoseSet train_set = plan_poses(train, &*mocap);
  const PoseSet val_set = plan_poses(val, &*mocap);
  const std::vector<PoseSet> test_sets = {plan_poses(test, &*mocap), plan_poses(far, &*mocap)};
  const double planning_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - planned).count();
  std::printf("planned %d + %d + %d + %d clips' poses in %.1f s\n", train.clips, val.clips,
              test.clips, far.clips, planning_s);
  std::printf("%6s %9s %11s %6s %9s %9s %13s %7s\n", "frames", "noise_px", "hand_shapes", "epoch",
              "val", "test", "test-far", "s");

  nlohmann::json results = nlohmann::json::array();
  for (const int n : frames) {
    for (const double noise : noise_px) {
      const FeatureOptions o{n, noise, hand_shapes};
      const Outcome outcome = train_and_test(train_set, val_set, test_sets, o, train_options);
      const double test_accuracy = accuracy(outcome.test_predictions[0], test_sets[0].labels);
      const double far_accuracy = accuracy(outcome.test_predictions[1], test_sets[1].labels);
      std::printf("%6d %9.2f %11s %6d %8.1f%% %8.1f%% %12.1f%% %7.1f\n", n, noise,
                  hand_shapes ? "yes" : "no", outcome.best_epoch, 100 * outcome.val_accuracy,
                  100 * test_accuracy, 100 * far_accuracy, outcome.seconds);
      std::fflush(stdout);
      results.push_back(
          {{"frames", n},
           {"noise_px", noise},
           {"hand_shapes", hand_shapes},
           {"best_epoch", outcome.best_epoch},
           {"val_accuracy", outcome.val_accuracy},
           {"test_accuracy", test_accuracy},
           {"test_by_distance", band_accuracy(outcome.test_predictions[0], test_sets[0])},
           {"test_far_accuracy", far_accuracy},
           {"seconds", outcome.seconds}});
    }
  }
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << nlohmann::json{{"epochs", train_options.epochs},
                          {"seed", train_options.seed},
                          {"train_clips", train.clips},
                          {"results", results}}
               .dump(1)
        << '\n';
    if (!out) {
      std::fprintf(stderr, "bench_pose_ceiling: --json %s: could not write\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
