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
// alone and with its class probabilities averaged with the pose route's.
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

// A cache's clips in memory: tensors (N, T, 6, S, S) as float16, keypoints (N, T, K, 2) in the
// crops (NaN where unknown), labels (N) and ground-truth distances (N, metres).
struct PosedClips {
  torch::Tensor clips, keypoints, labels, distance;
  int64_t size() const { return clips.defined() ? clips.size(0) : 0; }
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

// One 2-D convolution, then batch norm and ReLU, for each (in, out, stride, dilation, kernel).
struct Conv {
  int in, out, stride = 1, dilation = 1, kernel = 3;
};
nn::Sequential conv_bn_relu(std::initializer_list<Conv> convolutions) {
  nn::Sequential sequence;
  for (const Conv& c : convolutions) {
    sequence->push_back(nn::Conv2d(nn::Conv2dOptions(c.in, c.out, c.kernel)
                                       .stride(c.stride)
                                       .padding(c.dilation * (c.kernel / 2))
                                       .dilation(c.dilation)
                                       .bias(false)));
    sequence->push_back(nn::BatchNorm2d(c.out));
    sequence->push_back(nn::ReLU());
  }
  return sequence;
}

// The pose network: frames (B, T, C, S, S) -> keypoints (B, T, K, 2) in the crops' coordinates.
class PoseNetImpl : public nn::Module {
 public:
  PoseNetImpl(int in_channels, int width, int keypoints) {
    const int w = width;
    down2_ = register_module("down2", conv_bn_relu({{in_channels, w / 2, 2}, {w / 2, w}}));
    down4_ = register_module("down4", conv_bn_relu({{w, 2 * w, 2}, {2 * w, 2 * w}}));
    // At S/8 a dilated convolution: a hand's heatmap sees the whole person.
    down8_ = register_module("down8", conv_bn_relu({{2 * w, 4 * w, 2}, {4 * w, 4 * w, 1, 2}}));
    lateral4_ = register_module("lateral4", conv_bn_relu({{4 * w, 2 * w, 1, 1, 1}}));
    up4_ = register_module("up4", conv_bn_relu({{2 * w, 2 * w}}));
    lateral2_ = register_module("lateral2", conv_bn_relu({{2 * w, w, 1, 1, 1}}));
    up2_ = register_module("up2", conv_bn_relu({{w, w}}));
    heatmaps_ = register_module("heatmaps", nn::Conv2d(nn::Conv2dOptions(w, keypoints, 1)));
  }

  torch::Tensor forward(const torch::Tensor& clips) {
    const int64_t b = clips.size(0), t = clips.size(1);
    const auto x = clips.flatten(0, 1).to(torch::kFloat);  // (B T, C, S, S)
    const auto at2 = down2_->forward(x);
    const auto at4 = down4_->forward(at2);
    const auto at8 = down8_->forward(at4);
    const auto up4 = up4_->forward(at4 + lateral4_->forward(doubled(at8)));
    const auto up2 = up2_->forward(at2 + lateral2_->forward(doubled(up4)));
    const auto maps = heatmaps_->forward(up2);  // (B T, K, S/2, S/2)
    const auto k = maps.size(1), h = maps.size(2), w = maps.size(3);
    return model::soft_argmax(maps.view({b, t, k, h, w}).transpose(1, 2));
  }

 private:
  static torch::Tensor doubled(const torch::Tensor& x) {
    namespace F = nn::functional;
    return F::interpolate(x, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{2 * x.size(2), 2 * x.size(3)})
                                 .mode(torch::kNearest));
  }

  nn::Sequential down2_ = nullptr, down4_ = nullptr, down8_ = nullptr;
  nn::Sequential lateral4_ = nullptr, up4_ = nullptr, lateral2_ = nullptr, up2_ = nullptr;
  nn::Conv2d heatmaps_ = nullptr;
};
TORCH_MODULE(PoseNet);

struct PoseTraining {
  int epochs = 8;
  int frames_per_clip = 8;  // of each clip's T in a step (drawn at random)
  int batch_clips = 16;
  double learning_rate = 2e-3;  // AdamW, cosine annealed over the steps
  double weight_decay = 1e-4;
};

// The keypoints the network reads from every frame of `set` (N, T, K, 2).
torch::Tensor read_keypoints(PoseNet& net, const PosedClips& set) {
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < set.size(); i += 32) {
    const int64_t n = std::min<int64_t>(32, set.size() - i);
    parts.push_back(net->forward(set.clips.narrow(0, i, n)));
  }
  return torch::cat(parts);
}

json train_pose_network(PoseNet& net, const PosedClips& train, const PosedClips& val,
                        const PoseTraining& options) {
  std::vector<torch::Tensor> parameters = net->parameters();
  torch::optim::AdamW optimizer(
      parameters,
      torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));
  const int64_t steps_per_epoch = (train.size() + options.batch_clips - 1) / options.batch_clips;
  const int64_t total_steps = steps_per_epoch * options.epochs;
  const int64_t frames = train.clips.size(1);
  AugmentConfig augment;
  json epochs = json::array();
  int64_t step = 0;
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    const auto start = Clock::now();
    net->train();
    const auto order = torch::randperm(train.size(), torch::kLong);
    double loss_sum = 0;
    for (int64_t first = 0; first < train.size(); first += options.batch_clips, ++step) {
      const double lr = 0.5 * options.learning_rate *
                        (1 + std::cos(M_PI * static_cast<double>(step) / total_steps));
      for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
      const auto picked =
          order.narrow(0, first, std::min<int64_t>(options.batch_clips, train.size() - first));
      auto labels = train.labels.index_select(0, picked);
      auto keypoints = train.keypoints.index_select(0, picked);
      auto clips = model::augment_batch(train.clips.index_select(0, picked).to(torch::kFloat),
                                        labels, augment, &keypoints);
      const auto chosen =
          torch::randperm(frames, torch::kLong).narrow(0, 0, options.frames_per_clip);
      clips = clips.index_select(1, chosen);
      keypoints = keypoints.index_select(1, chosen);
      const auto loss = model::pose_loss(net->forward(clips), keypoints);
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
    }
    const double train_seconds = seconds_since(start);
    const double val_error =
        model::pose_loss(read_keypoints(net, val), val.keypoints).item<double>();
    const double train_error = loss_sum / steps_per_epoch;
    std::printf("pose epoch %d: train error %.4f, val error %.4f crop half-widths, %.0f s\n", epoch,
                train_error, val_error, train_seconds);
    std::fflush(stdout);
    epochs.push_back({{"epoch", epoch},
                      {"train_error", train_error},
                      {"val_error", val_error},
                      {"seconds", train_seconds}});
  }
  return epochs;
}

struct TemporalTraining {
  int epochs = 60;
  int batch = 64;
  double learning_rate = 2e-3;
  double weight_decay = 1e-4;
  double jitter = 0.01;  // Gaussian noise on the training keypoints, crop half-widths
};

// The temporal network's input: keypoints without NaN.
torch::Tensor known(const torch::Tensor& keypoints) {
  return torch::nan_to_num(keypoints, 0.0);
}

// Class probabilities (N, classes): the softmax of the scaled cosines.
torch::Tensor class_probabilities(model::PoseStream& net, const torch::Tensor& keypoints) {
  torch::NoGradGuard no_grad;
  net->eval();
  return (net->forward(known(keypoints)).cosine * kCosineScale).softmax(1);
}

struct TemporalResult {
  json record;
  torch::Tensor val_probabilities, test_probabilities;  // of the kept epoch
};

// Trains the temporal network on `train` keypoints (N, T, K, 2) and keeps the epoch most
// accurate on `val`.
TemporalResult train_temporal_network(const torch::Tensor& train, const torch::Tensor& train_labels,
                                      const torch::Tensor& val, const torch::Tensor& val_labels,
                                      const torch::Tensor& test, const TemporalTraining& options) {
  model::PoseStream net(kPoseKeypointCount, 64, kClassCount, 0.2);
  torch::optim::AdamW optimizer(
      net->parameters(),
      torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));
  const int64_t n = train.size(0);
  const int64_t steps_per_epoch = (n + options.batch - 1) / options.batch;
  const int64_t total_steps = steps_per_epoch * options.epochs;
  const auto mirror = torch::tensor({-1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}).view({1, 2, 3});
  TemporalResult result;
  double best = -1;
  int best_epoch = 0;
  int64_t step = 0;
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    net->train();
    const auto order = torch::randperm(n, torch::kLong);
    for (int64_t first = 0; first < n; first += options.batch, ++step) {
      const double lr = 0.5 * options.learning_rate *
                        (1 + std::cos(M_PI * static_cast<double>(step) / total_steps));
      for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
      const auto picked = order.narrow(0, first, std::min<int64_t>(options.batch, n - first));
      auto keypoints = known(train.index_select(0, picked));
      auto labels = train_labels.index_select(0, picked);
      const auto flipped = torch::rand({picked.size(0)}) < 0.5;
      keypoints =
          model::warped_keypoints(keypoints, mirror.expand({picked.size(0), 2, 3}), flipped);
      labels = torch::where(flipped, model::mirrored_labels(labels), labels);
      keypoints = keypoints + torch::randn_like(keypoints) * options.jitter;
      const auto logits = net->forward(keypoints).cosine * kCosineScale;
      const auto loss = torch::nn::functional::cross_entropy(logits, labels);
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
    }
    const auto val_probabilities = class_probabilities(net, val);
    const double accuracy =
        val_probabilities.argmax(1).eq(val_labels).to(torch::kDouble).mean().item<double>();
    if (accuracy > best) {
      best = accuracy;
      best_epoch = epoch;
      result.val_probabilities = val_probabilities;
      if (test.defined()) result.test_probabilities = class_probabilities(net, test);
    }
  }
  result.record = {{"best_val_accuracy", best}, {"best_epoch", best_epoch}};
  return result;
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
  PoseTraining pose;
  TemporalTraining temporal;
  int width = 32, max_clips = 0, threads = 2, seed = 1;
  app.add_option("--train", train_dir, "Training cache made with preprocess --poses")->required();
  app.add_option("--val", val_dir, "Validation cache made with preprocess --poses")->required();
  app.add_option("--test", test_dir, "Test cache made with preprocess --poses");
  app.add_option("--epochs", pose.epochs, "Pose network epochs")->check(CLI::PositiveNumber);
  app.add_option("--frames-per-clip", pose.frames_per_clip, "Frames of each clip in a step")
      ->check(CLI::PositiveNumber);
  app.add_option("--width", width, "Pose network channels at S/2 (twice at S/4, 4 times at S/8)")
      ->check(CLI::Range(4, 256));
  app.add_option("--temporal-epochs", temporal.epochs, "Temporal network epochs")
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
  if (pose.frames_per_clip > train.clips.size(1)) {
    std::fprintf(stderr, "--frames-per-clip %d: the clips have %ld frames\n", pose.frames_per_clip,
                 static_cast<long>(train.clips.size(1)));
    return 1;
  }
  std::printf("%ld training, %ld validation, %ld test clips loaded in %.0f s\n",
              static_cast<long>(train.size()), static_cast<long>(val.size()),
              static_cast<long>(test.size()), seconds_since(loading));

  PoseNet net(ClipTensor::kChannels, width, kPoseKeypointCount);
  int64_t parameters = 0;
  for (const auto& p : net->parameters()) parameters += p.numel();
  const auto training = Clock::now();
  json report = {{"train", train_dir},
                 {"val", val_dir},
                 {"test", test_dir},
                 {"width", width},
                 {"parameters", parameters},
                 {"epochs", pose.epochs},
                 {"frames_per_clip", pose.frames_per_clip},
                 {"seed", seed},
                 {"threads", threads}};
  if (load_path.empty()) {
    report["pose_epochs"] = train_pose_network(net, train, val, pose);
    report["pose_training_seconds"] = seconds_since(training);
  } else {
    try {
      torch::load(net, load_path);
    } catch (const c10::Error& e) {
      std::fprintf(stderr, "--load %s: not a pose network of width %d (%s)\n", load_path.c_str(),
                   width, e.what_without_backtrace());
      return 1;
    }
    report["loaded"] = load_path;
  }
  if (!save_path.empty()) torch::save(net, save_path);

  const auto reading = Clock::now();
  const auto train_read = read_keypoints(net, train);
  const auto val_read = read_keypoints(net, val);
  const auto test_read = test.size() > 0 ? read_keypoints(net, test) : torch::Tensor{};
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
    const auto result = train_temporal_network(
        on_truth ? train.keypoints : train_read, train.labels, on_truth ? val.keypoints : val_read,
        val.labels, test.size() > 0 ? (on_truth ? test.keypoints : test_read) : torch::Tensor{},
        temporal);
    json record = result.record;
    record["seconds"] = seconds_since(start);
    record["val"] = accuracy_json(result.val_probabilities, val);
    if (test.size() > 0) record["test"] = accuracy_json(result.test_probabilities, test);
    if (!on_truth) pose_probabilities = {result.val_probabilities, result.test_probabilities};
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
