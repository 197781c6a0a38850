#include "model/pose_route_training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <system_error>
#include <utility>

#include "digfleet/core/pose_tracks.hpp"
#include "model/augment.hpp"
#include "model/model_impl.hpp"
#include "model/schedule.hpp"
#include "model/tagged_archive.hpp"
#include "model/weight_average.hpp"

namespace digfleet::perception::model {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void set_learning_rate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

}  // namespace

Status load_pose_network(PoseNetwork& net, const fs::path& file) {
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  for (const auto& t : net->named_parameters(true))
    shapes.emplace_back(t.key(), t.value().sizes().vec());
  for (const auto& t : net->named_buffers(true))
    shapes.emplace_back(t.key(), t.value().sizes().vec());
  try {
    torch::load(net, file.string());
  } catch (const c10::Error& e) {
    return Error{file.string() + ": not a pose network (" + first_line(e.what_without_backtrace()) +
                 ")"};
  }
  std::size_t i = 0;
  const auto check = [&](const std::string& name, const torch::Tensor& tensor) -> Status {
    const auto& [expected_name, expected] = shapes[i++];
    if (name != expected_name || tensor.sizes().vec() != expected) {
      return Error{file.string() + ": its " + name + " is " + c10::str(tensor.sizes()) +
                   ", the configuration's pose network has " +
                   c10::str(c10::IntArrayRef(expected)) + " (another model.pose_network_width?)"};
    }
    return Status::success();
  };
  for (const auto& t : net->named_parameters(true)) {
    if (Status s = check(t.key(), t.value()); !s) return s;
  }
  for (const auto& t : net->named_buffers(true)) {
    if (Status s = check(t.key(), t.value()); !s) return s;
  }
  return Status::success();
}

torch::Tensor read_keypoints(PoseNetwork& net, const torch::Tensor& clips) {
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<torch::Tensor> parts;
  // A few clips at a time: batches of hundreds of frames run many times slower a frame (their
  // activations leave the caches).
  constexpr int64_t kClipsAtATime = 1;
  for (int64_t i = 0; i < clips.size(0); i += kClipsAtATime) {
    parts.push_back(
        net->forward(clips.narrow(0, i, std::min<int64_t>(kClipsAtATime, clips.size(0) - i))));
  }
  return torch::cat(parts);
}

std::vector<PoseEpochReport> train_pose_network(
    PoseNetwork& net, const PosedClipSet& train, const PosedClipSet& val,
    const PoseRouteTraining& options, const AugmentConfig& augment,
    const std::function<void(const TrainProgress&)>& progress,
    const std::function<void(const PoseEpochReport&)>& epoch_done) {
  torch::optim::AdamW optimizer(
      net->parameters(),
      torch::optim::AdamWOptions(options.pose_learning_rate).weight_decay(options.weight_decay));
  const int64_t batches = (train.size() + options.pose_batch_clips - 1) / options.pose_batch_clips;
  const int64_t total_steps = batches * options.pose_epochs;
  const int64_t frames = train.clips.size(1);
  const int64_t frames_per_step = std::min<int64_t>(options.frames_per_clip, frames);
  std::vector<PoseEpochReport> reports;
  int64_t step = 0;
  for (int epoch = 1; epoch <= options.pose_epochs; ++epoch) {
    const auto start = Clock::now();
    net->train();
    const auto order = torch::randperm(train.size(), torch::kLong);
    double error_sum = 0;
    int64_t batch = 0;
    for (int64_t first = 0; first < train.size(); first += options.pose_batch_clips, ++step) {
      set_learning_rate(optimizer, cosine_annealed(options.pose_learning_rate, step, total_steps));
      const auto picked =
          order.narrow(0, first, std::min<int64_t>(options.pose_batch_clips, train.size() - first));
      auto labels = train.labels.index_select(0, picked);
      auto keypoints = train.keypoints.index_select(0, picked);
      auto clips = augment_batch(train.clips.index_select(0, picked).to(torch::kFloat), labels,
                                 augment, &keypoints);
      const auto chosen = torch::randperm(frames, torch::kLong).narrow(0, 0, frames_per_step);
      clips = clips.index_select(1, chosen);
      keypoints = keypoints.index_select(1, chosen);
      const auto loss = pose_loss(net->forward(clips), keypoints);
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      error_sum += loss.item<double>();
      ++batch;
      if (progress) {
        progress({epoch, options.pose_epochs, static_cast<int>(batch), static_cast<int>(batches),
                  error_sum / static_cast<double>(batch), 0.0});
      }
    }
    PoseEpochReport report;
    report.epoch = epoch;
    report.seconds = seconds_since(start);
    report.train_error = error_sum / static_cast<double>(batches);
    report.val_error = pose_loss(read_keypoints(net, val.clips), val.keypoints).item<double>();
    reports.push_back(report);
    if (epoch_done) epoch_done(report);
  }
  return reports;
}

torch::Tensor mirrored_where(const torch::Tensor& keypoints, const torch::Tensor& flipped) {
  const int64_t b = keypoints.size(0);
  const auto mirror = torch::tensor({-1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}).view({1, 2, 3});
  const auto identity = torch::tensor({1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}).view({1, 2, 3});
  const auto theta = torch::where(flipped.view({-1, 1, 1}), mirror, identity).expand({b, 2, 3});
  return warped_keypoints(keypoints, theta, flipped);
}

torch::Tensor class_probabilities(PoseStream& net, const torch::Tensor& keypoints,
                                  double cosine_scale) {
  torch::NoGradGuard no_grad;
  net->eval();
  return (net->forward(known_keypoints(keypoints)).cosine * cosine_scale).softmax(1);
}

TemporalTrainingResult train_temporal_network(
    PoseStream& net, const torch::Tensor& train_keypoints, const torch::Tensor& train_labels,
    const torch::Tensor& val_keypoints, const torch::Tensor& val_labels,
    const PoseRouteTraining& options, double cosine_scale, std::uint64_t seed,
    const std::function<void(const EpochReport&)>& epoch_done) {
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(options.temporal_learning_rate)
                                    .weight_decay(options.weight_decay));
  const int64_t n = train_keypoints.size(0);
  const int64_t batches = (n + options.temporal_batch - 1) / options.temporal_batch;
  const int64_t total_steps = batches * options.temporal_epochs;
  std::vector<torch::Tensor> weights = averaged_tensors(*net);
  std::vector<torch::Tensor> best_weights;
  TemporalTrainingResult result;
  int64_t step = 0;
  for (int epoch = 1; epoch <= options.temporal_epochs; ++epoch) {
    const auto start = Clock::now();
    torch::manual_seed(seed * 1000003ULL + static_cast<std::uint64_t>(epoch));
    net->train();
    const auto order = torch::randperm(n, torch::kLong);
    double loss_sum = 0, lr = 0;
    int64_t correct = 0;
    for (int64_t first = 0; first < n; first += options.temporal_batch, ++step) {
      lr = cosine_annealed(options.temporal_learning_rate, step, total_steps);
      set_learning_rate(optimizer, lr);
      const auto picked =
          order.narrow(0, first, std::min<int64_t>(options.temporal_batch, n - first));
      const int64_t count = picked.size(0);
      auto keypoints = known_keypoints(train_keypoints.index_select(0, picked));
      auto labels = train_labels.index_select(0, picked);
      const auto flipped = torch::rand({count}) < 0.5;
      keypoints = mirrored_where(keypoints, flipped);
      labels = torch::where(flipped, mirrored_labels(labels), labels);
      keypoints = keypoints + torch::randn_like(keypoints) * options.keypoint_jitter;
      const auto logits = net->forward(keypoints).cosine * cosine_scale;
      const auto loss = torch::nn::functional::cross_entropy(logits, labels);
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>() * static_cast<double>(count);
      correct += logits.argmax(1).eq(labels).sum().item<int64_t>();
    }
    const auto probabilities = class_probabilities(net, val_keypoints, cosine_scale);
    EpochReport report;
    report.epoch = epoch;
    report.train_loss = loss_sum / static_cast<double>(n);
    report.train_accuracy = static_cast<double>(correct) / static_cast<double>(n);
    report.val_accuracy =
        probabilities.argmax(1).eq(val_labels).to(torch::kDouble).mean().item<double>();
    report.val_loss = -probabilities.gather(1, val_labels.unsqueeze(1))
                           .clamp_min(1e-12)
                           .log()
                           .mean()
                           .item<double>();
    report.learning_rate = lr;
    report.seconds = seconds_since(start);
    result.epochs.push_back(report);
    if (report.val_accuracy > result.best_val_accuracy) {
      result.best_val_accuracy = report.val_accuracy;
      result.best_val_loss = report.val_loss;
      result.best_epoch = epoch;
      best_weights = cloned(weights);
    }
    if (epoch_done) epoch_done(report);
  }
  if (!best_weights.empty()) copy_into(weights, best_weights);
  return result;
}

Result<TrainReport> train_pose_route(const TrainConfig& config, const TrainRun& run,
                                     const PosedClipSet& train, const PosedClipSet& val) {
  const auto started = Clock::now();
  auto created = GestureModel::create(config.model, config.seed);
  if (!created) return created.error();
  auto* route = dynamic_cast<PoseRouteImpl*>(created->impl().net.get());
  if (route == nullptr) {
    return Error{"train_pose_route: model.architecture is \"" + config.model.architecture +
                 "\", not \"pose-route\""};
  }
  TrainReport report;
  report.train_clips = static_cast<int>(train.size());
  report.val_clips = static_cast<int>(val.size());

  // Stage 1: the pose network, trained or read.
  const fs::path own_stage = run.out.string() + ".pose-network.pt";
  std::error_code ec;
  const fs::path stage_file = !run.pose_network.empty()                          ? run.pose_network
                              : run.resume && fs::is_regular_file(own_stage, ec) ? own_stage
                                                                                 : fs::path{};
  PoseNetwork& pose_network = route->pose_network();
  if (!stage_file.empty()) {
    if (Status s = load_pose_network(pose_network, stage_file); !s) {
      return Error{(run.pose_network.empty() ? "--resume: " : "--pose-network ") +
                   s.error().message};
    }
  } else {
    report.pose_epochs = train_pose_network(pose_network, train, val, config.pose_route,
                                            config.augment, run.progress, run.pose_epoch_done);
    try {
      torch::save(pose_network, own_stage.string());
    } catch (const c10::Error& e) {
      return Error{own_stage.string() +
                   ": cannot write the pose network: " + first_line(e.what_without_backtrace())};
    }
  }

  // Stage 2: the temporal network on what the pose network reads.
  const auto reading = Clock::now();
  const auto train_keypoints = read_keypoints(pose_network, train.clips);
  const auto val_keypoints = read_keypoints(pose_network, val.clips);
  report.keypoint_reading_seconds = seconds_since(reading);
  const TemporalTrainingResult temporal = train_temporal_network(
      route->temporal(), train_keypoints, train.labels, val_keypoints, val.labels,
      config.pose_route, config.model.cosine_scale, config.seed, run.epoch_done);
  report.epochs = temporal.epochs;
  report.best_epoch = temporal.best_epoch;
  report.best_val_accuracy = temporal.best_val_accuracy;
  report.best_val_loss = temporal.best_val_loss;
  created->impl().net->eval();
  if (Status s = created->save(run.out); !s) return s.error();
  report.seconds = seconds_since(started);
  report.total_seconds = report.seconds;
  return report;
}

}  // namespace digfleet::perception::model
