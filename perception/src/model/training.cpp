#include "digfleet/perception/training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>

#include "digfleet/perception/dataset_cache.hpp"
#include "model/augment.hpp"
#include "model/lion.hpp"
#include "model/model_impl.hpp"
#include "model/pose_head.hpp"
#include "model/pose_route_training.hpp"
#include "model/rstdal.hpp"
#include "model/schedule.hpp"
#include "model/tagged_archive.hpp"
#include "model/weight_average.hpp"

namespace digfleet::perception {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using model::first_line;

// --- configuration --------------------------------------------------------------------------

template <typename T>
Status read_key(const json& object, const std::string& key, T& value, const std::string& where) {
  try {
    value = object.at(key).get<T>();
  } catch (const json::exception& e) {
    return Error{where + ": " + key + ": " + e.what()};
  }
  return Status::success();
}

Status read_section(const json& object, const std::string& where,
                    const std::map<std::string, std::function<Status(const json&)>>& fields) {
  if (!object.is_object()) return Error{where + ": must be a JSON object"};
  for (const auto& [key, value] : object.items()) {
    const auto found = fields.find(key);
    if (found == fields.end()) return Error{where + ": unknown key '" + key + "'"};
    if (Status s = found->second(object); !s) return s;
  }
  return Status::success();
}

template <typename T>
std::function<Status(const json&)> field(const std::string& key, T& value,
                                         const std::string& where) {
  return [&value, key, where](const json& object) { return read_key(object, key, value, where); };
}

json margin_json(const MarginParameters& m) {
  return {{"mu", m.mu},         {"rho0_m", m.rho0_m}, {"lambda", m.lambda},
          {"gamma1", m.gamma1}, {"gamma2", m.gamma2}, {"gamma3", m.gamma3}};
}

// --- data -----------------------------------------------------------------------------------
}  // namespace

std::vector<int> select_clips(const std::vector<int>& labels, const ClipSelection& selection) {
  // Fisher-Yates with the generator's raw output: the same draw on every platform.
  std::vector<int> order(labels.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(selection.seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  std::map<int, int> taken;
  std::vector<int> kept;
  for (const int i : order) {
    const int label = labels[static_cast<std::size_t>(i)];
    if (!selection.labels.empty() && std::find(selection.labels.begin(), selection.labels.end(),
                                               label) == selection.labels.end()) {
      continue;
    }
    const auto limit = selection.per_label_limit.find(label);
    if (limit != selection.per_label_limit.end() && taken[label] >= limit->second) continue;
    if (selection.max_clips > 0 && static_cast<int>(kept.size()) >= selection.max_clips) break;
    ++taken[label];
    kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

namespace {

struct ClipSet {
  torch::Tensor clips;      // (N, T, 6, S, S) float16
  torch::Tensor labels;     // (N) int64
  torch::Tensor distance;   // (N) float, ground truth (m)
  torch::Tensor flow;       // (N) float, xi (px)
  torch::Tensor keypoints;  // (N, T, K, 2) float, in the crops (CachedClip); with poses only
  int64_t size() const { return labels.defined() ? labels.size(0) : 0; }
};

// Whether an --init model's weights fit the configuration's network: everything but the frame
// selection, the flow's preset and the camera-motion compensation, which change what the network
// sees and not its shape, must agree.
bool same_architecture(ModelConfig a, ModelConfig b) {
  a.selection_time_weight = b.selection_time_weight;
  a.flow_preset = b.flow_preset;
  a.compensate_camera_motion = b.compensate_camera_motion;
  return model_config_to_json(a) == model_config_to_json(b);
}

// Copies every parameter and buffer of `from` into the tensor of the same name in `to`; `to`'s
// others keep their values.
void copy_shared_tensors(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto parameters = from.named_parameters(true);
  for (auto& p : to.named_parameters(true)) {
    if (const auto* source = parameters.find(p.key())) p.value().copy_(*source);
  }
  const auto buffers = from.named_buffers(true);
  for (auto& b : to.named_buffers(true)) {
    if (const auto* source = buffers.find(b.key())) b.value().copy_(*source);
  }
}

// A model learns the frames its caches' selection picked and the flow their preset computed, and
// a front end feeds it frames picked with the model's selection_time_weight and flow computed
// with its flow_preset: the two must agree. Caches without a record (made by hand, or before the
// record) are taken as they are.
Status check_cache_front_end(const fs::path& folder, const ModelConfig& config) {
  std::ifstream record(folder / "cache.json");
  if (!record) return Status::success();
  try {
    const json fingerprint = json::parse(record);
    const double made_with = fingerprint.value("time_weight", ModelConfig{}.selection_time_weight);
    if (made_with != config.selection_time_weight) {
      std::ostringstream message;
      message << (folder / "cache.json").string() << ": the cache's frames were selected with time "
              << "weight " << made_with << ", the model's configuration says "
              << config.selection_time_weight << " (model.selection_time_weight)";
      return Error{message.str()};
    }
    const std::string flow = fingerprint.value("flow_preset", "medium");
    if (flow != flow_preset_name(config.flow_preset)) {
      return Error{(folder / "cache.json").string() +
                   ": the cache's flow was computed with DIS's " + flow +
                   " preset, the model's configuration says " +
                   flow_preset_name(config.flow_preset) + " (model.flow_preset)"};
    }
    const bool compensated = fingerprint.value("compensate_camera_motion", false);
    if (compensated != config.compensate_camera_motion) {
      return Error{(folder / "cache.json").string() + ": the cache's crops were made " +
                   (compensated ? "with" : "without") + " the camera's motion taken out, the " +
                   "model's configuration says " +
                   (config.compensate_camera_motion ? "true" : "false") +
                   " (model.compensate_camera_motion)"};
    }
  } catch (const json::exception& e) {
    return Error{(folder / "cache.json").string() + ": " + e.what()};
  }
  return Status::success();
}

// The caches' clips as one set. Clips with more frames than the model takes (all the same
// number) are kept whole when `keep_extra_frames`, for training to draw from (AugmentConfig::
// jitter_frames), and cut to each segment's middle frame otherwise.
Result<ClipSet> load_caches(const std::vector<fs::path>& folders, const ModelConfig& config,
                            const ClipSelection& selection, bool keep_extra_frames,
                            bool with_keypoints = false) {
  std::vector<fs::path> all_files;
  std::vector<int> all_labels;
  for (const fs::path& folder : folders) {
    if (auto same = check_cache_front_end(folder, config); !same) return same.error();
    auto index = read_cache_index(folder);
    if (!index) return index.error();
    for (const CacheIndexEntry& entry : *index) {
      all_files.push_back(entry.file);
      all_labels.push_back(entry.label_id);
    }
  }
  std::vector<fs::path> files;
  for (const int i : select_clips(all_labels, selection)) {
    files.push_back(all_files[static_cast<std::size_t>(i)]);
  }
  if (files.empty()) return Error{"no clips in the given caches"};
  ClipSet set;
  const int64_t n = static_cast<int64_t>(files.size());
  set.labels = torch::empty({n}, torch::kLong);
  set.distance = torch::empty({n});
  set.flow = torch::empty({n});
  int cached_frames = 0;  // the first clip's; every clip of the set must have as many
  torch::Tensor kept;     // the frames each clip keeps: all, or each segment's middle one
  for (int64_t i = 0; i < n; ++i) {
    auto clip = read_cached_clip(files[static_cast<std::size_t>(i)]);
    if (!clip) return clip.error();
    if (i == 0) {
      cached_frames = clip->tensor.frames;
      kept = keep_extra_frames || cached_frames <= config.frames
                 ? torch::arange(cached_frames, torch::kLong)
                 : model::segment_frames(cached_frames, config.frames, false);
      set.clips = torch::empty({n, kept.size(0), ClipTensor::kChannels, config.size, config.size},
                               torch::kHalf);
    }
    if (clip->tensor.frames < config.frames || clip->tensor.size != config.size) {
      return Error{files[static_cast<std::size_t>(i)].string() + ": " +
                   std::to_string(clip->tensor.frames) + " frames of " +
                   std::to_string(clip->tensor.size) + " px, the model takes " +
                   std::to_string(config.frames) + " of " + std::to_string(config.size) +
                   " (or more frames, to draw from)"};
    }
    if (clip->tensor.frames != cached_frames) {
      return Error{files[static_cast<std::size_t>(i)].string() + ": " +
                   std::to_string(clip->tensor.frames) + " frames, the set's first clip " +
                   std::to_string(cached_frames) + ": every clip must have as many"};
    }
    if (clip->label_id < 0 || clip->label_id >= kClassCount) {
      return Error{files[static_cast<std::size_t>(i)].string() + ": label " +
                   std::to_string(clip->label_id) + " out of range"};
    }
    const auto frames = torch::from_blob(
        clip->tensor.data.data(), {cached_frames, ClipTensor::kChannels, config.size, config.size});
    set.clips[i].copy_(frames.index_select(0, kept).to(torch::kHalf));
    if (with_keypoints) {
      const std::string& file = files[static_cast<std::size_t>(i)].string();
      if (clip->keypoint_count == 0) {
        return Error{file +
                     ": no keypoints in the cached clip (pose_loss_weight and the pose route need "
                     "caches made with digfleet preprocess --poses)"};
      }
      if (cached_frames != config.frames) {
        return Error{file + ": " + std::to_string(cached_frames) + " frames; pose_loss_weight " +
                     "and the pose route need caches of model.frames (" +
                     std::to_string(config.frames) + ")"};
      }
      if (i == 0) {
        set.keypoints = torch::empty({n, cached_frames, clip->keypoint_count, 2}, torch::kFloat);
      } else if (clip->keypoint_count != set.keypoints.size(2)) {
        return Error{file + ": " + std::to_string(clip->keypoint_count) +
                     " keypoints, the set's first clip " + std::to_string(set.keypoints.size(2))};
      }
      set.keypoints[i].copy_(
          torch::from_blob(clip->keypoints.data(), {cached_frames, clip->keypoint_count, 2}));
    }
    set.labels[i] = clip->label_id;
    set.distance[i] = static_cast<float>(clip->distance_m);
    set.flow[i] = static_cast<float>(clip->tensor.mean_flow_px);
  }
  return set;
}

struct Evaluation {
  double loss = 0;
  double accuracy = 0;
};

Evaluation evaluate(model::Classifier& net, const ClipSet& set, double scale) {
  torch::NoGradGuard no_grad;
  net->eval();
  double loss = 0;
  int64_t correct = 0;
  const int64_t n = set.size();
  for (int64_t start = 0; start < n; start += 64) {
    const int64_t count = std::min<int64_t>(64, n - start);
    const auto x = set.clips.narrow(0, start, count).to(torch::kFloat);
    const auto y = set.labels.narrow(0, start, count);
    const auto cosine = net->forward(x).cosine;
    loss += model::cosine_cross_entropy(cosine, y, scale).item<double>() * double(count);
    correct += (cosine.argmax(1) == y).sum().item<int64_t>();
  }
  return {loss / double(n), double(correct) / double(n)};
}

// Whether an epoch's validation figures beat the kept model's (`keep`: "val-loss" or
// "val-accuracy", ties to the lower loss); the first epoch always does.
bool is_better(const std::string& keep, const Evaluation& v, const TrainReport& kept) {
  if (kept.best_epoch == 0) return !std::isnan(v.loss);
  if (keep == "val-accuracy" && v.accuracy != kept.best_val_accuracy) {
    return v.accuracy > kept.best_val_accuracy;
  }
  return v.loss < kept.best_val_loss;
}

// Learning rate at a step: linear warm-up, then cosine annealing to the minimum.
double learning_rate_at(const TrainConfig& c, int64_t step, int64_t total) {
  return model::warmup_cosine(c.learning_rate, c.min_learning_rate, c.warmup_steps, step, total);
}

json epoch_json(const EpochReport& e) {
  return {{"epoch", e.epoch},
          {"train_loss", e.train_loss},
          {"train_accuracy", e.train_accuracy},
          {"val_loss", e.val_loss},
          {"val_accuracy", e.val_accuracy},
          {"learning_rate", e.learning_rate},
          {"seconds", e.seconds},
          {"margin", margin_json(e.margin)}};
}

// Written with pose supervision only, so that the reports from before it read the same.
json epoch_json_of(const EpochReport& e) {
  json j = epoch_json(e);
  if (e.train_pose_error > 0) j["train_pose_error"] = e.train_pose_error;
  return j;
}

EpochReport epoch_from_json(const json& j) {
  EpochReport e;
  e.epoch = j.at("epoch");
  e.train_loss = j.at("train_loss");
  e.train_accuracy = j.at("train_accuracy");
  e.val_loss = j.at("val_loss");
  e.val_accuracy = j.at("val_accuracy");
  e.learning_rate = j.at("learning_rate");
  e.seconds = j.at("seconds");
  e.train_pose_error = j.value("train_pose_error", 0.0);
  const json& m = j.at("margin");
  e.margin = {m.at("mu"),     m.at("rho0_m"), m.at("lambda"),
              m.at("gamma1"), m.at("gamma2"), m.at("gamma3")};
  return e;
}

}  // namespace

namespace {

// A configuration file's JSON with its "base" resolved: the base file's (itself resolved, its
// path relative to this file's folder) with this file's keys merged over it (JSON merge patch:
// objects merge key by key, anything else replaces). `depth` counts the files above this one.
Result<json> resolved_config_json(const fs::path& file, int depth) {
  constexpr int kMaxBaseDepth = 8;
  if (depth > kMaxBaseDepth) {
    return Error{file.string() + ": base: more than " + std::to_string(kMaxBaseDepth) +
                 " configurations deep (a cycle?)"};
  }
  std::ifstream in(file);
  if (!in) return Error{file.string() + ": cannot open the training configuration"};
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::exception& e) {
    return Error{file.string() + ": " + e.what()};
  }
  if (!j.is_object() || !j.contains("base")) return j;
  if (!j["base"].is_string()) return Error{file.string() + ": base: must be a file name"};
  const fs::path base_file = file.parent_path() / j["base"].get<std::string>();
  auto base = resolved_config_json(base_file, depth + 1);
  if (!base) return Error{file.string() + ": base: " + base.error().message};
  j.erase("base");
  json merged = *base;
  merged.merge_patch(j);
  return merged;
}

}  // namespace

Result<TrainConfig> load_train_config(const fs::path& file) {
  auto j = resolved_config_json(file, 0);
  if (!j) return j.error();
  return parse_train_config(j->dump(), file.string());
}

Result<TrainConfig> parse_train_config(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    return Error{source + ": " + e.what()};
  }
  TrainConfig c;
  const std::string& w = source;
  bool has_pose_route = false;
  std::map<std::string, std::function<Status(const json&)>> fields = {
      {"loss", field("loss", c.loss, w)},
      {"learn_margin", field("learn_margin", c.learn_margin, w)},
      {"margin_warmup_epochs", field("margin_warmup_epochs", c.margin_warmup_epochs, w)},
      {"optimizer", field("optimizer", c.optimizer, w)},
      {"learning_rate", field("learning_rate", c.learning_rate, w)},
      {"min_learning_rate", field("min_learning_rate", c.min_learning_rate, w)},
      {"warmup_steps", field("warmup_steps", c.warmup_steps, w)},
      {"weight_decay", field("weight_decay", c.weight_decay, w)},
      {"beta1", field("beta1", c.beta1, w)},
      {"beta2", field("beta2", c.beta2, w)},
      {"epochs", field("epochs", c.epochs, w)},
      {"batch_size", field("batch_size", c.batch_size, w)},
      {"patience", field("patience", c.patience, w)},
      {"keep", field("keep", c.keep, w)},
      {"weight_average_decay", field("weight_average_decay", c.weight_average_decay, w)},
      {"pose_loss_weight", field("pose_loss_weight", c.pose_loss_weight, w)},
      {"pose_head_features", field("pose_head_features", c.pose_head_features, w)},
      {"pose_head_layers", field("pose_head_layers", c.pose_head_layers, w)},
      {"seed", field("seed", c.seed, w)},
      {"threads", field("threads", c.threads, w)},
      {"model",
       [&](const json& o) -> Status {
         auto m = model_config_from_json(o.at("model").dump(), w);
         if (!m) return m.error();
         c.model = *m;
         return Status::success();
       }},
      {"margin",
       [&](const json& o) {
         const std::string where = w + ": margin";
         MarginParameters& m = c.margin;
         return read_section(o.at("margin"), where,
                             {{"mu", field("mu", m.mu, where)},
                              {"rho0_m", field("rho0_m", m.rho0_m, where)},
                              {"lambda", field("lambda", m.lambda, where)},
                              {"gamma1", field("gamma1", m.gamma1, where)},
                              {"gamma2", field("gamma2", m.gamma2, where)},
                              {"gamma3", field("gamma3", m.gamma3, where)}});
       }},
      {"pose_route",
       [&](const json& o) {
         has_pose_route = true;
         const std::string where = w + ": pose_route";
         PoseRouteTraining& p = c.pose_route;
         return read_section(
             o.at("pose_route"), where,
             {{"pose_epochs", field("pose_epochs", p.pose_epochs, where)},
              {"frames_per_clip", field("frames_per_clip", p.frames_per_clip, where)},
              {"pose_batch_clips", field("pose_batch_clips", p.pose_batch_clips, where)},
              {"pose_learning_rate", field("pose_learning_rate", p.pose_learning_rate, where)},
              {"temporal_epochs", field("temporal_epochs", p.temporal_epochs, where)},
              {"temporal_batch", field("temporal_batch", p.temporal_batch, where)},
              {"temporal_learning_rate",
               field("temporal_learning_rate", p.temporal_learning_rate, where)},
              {"weight_decay", field("weight_decay", p.weight_decay, where)},
              {"keypoint_jitter", field("keypoint_jitter", p.keypoint_jitter, where)}});
       }},
      {"augment",
       [&](const json& o) {
         const std::string where = w + ": augment";
         AugmentConfig& a = c.augment;
         return read_section(
             o.at("augment"), where,
             {{"enabled", field("enabled", a.enabled, where)},
              {"flip_probability", field("flip_probability", a.flip_probability, where)},
              {"max_rotation_deg", field("max_rotation_deg", a.max_rotation_deg, where)},
              {"min_scale", field("min_scale", a.min_scale, where)},
              {"max_scale", field("max_scale", a.max_scale, where)},
              {"max_shift", field("max_shift", a.max_shift, where)},
              {"brightness", field("brightness", a.brightness, where)},
              {"contrast", field("contrast", a.contrast, where)},
              {"noise_sigma", field("noise_sigma", a.noise_sigma, where)},
              {"jitter_frames", field("jitter_frames", a.jitter_frames, where)}});
       }},
  };
  if (Status s = read_section(j, w, fields); !s) return s.error();
  if (has_pose_route && c.model.architecture != "pose-route") {
    return Error{w + ": pose_route needs model.architecture \"pose-route\", is \"" +
                 c.model.architecture + "\""};
  }
  if (c.loss != "rstdal" && c.loss != "cross-entropy") {
    return Error{w + ": loss must be \"rstdal\" or \"cross-entropy\", is \"" + c.loss + "\""};
  }
  if (c.keep != "val-loss" && c.keep != "val-accuracy") {
    return Error{w + ": keep must be \"val-loss\" or \"val-accuracy\", is \"" + c.keep + "\""};
  }
  if (c.optimizer != "lion" && c.optimizer != "adamw") {
    return Error{w + ": optimizer must be \"lion\" or \"adamw\", is \"" + c.optimizer + "\""};
  }
  if (c.epochs < 1 || c.batch_size < 1 || c.learning_rate <= 0 || c.threads < 1) {
    return Error{w + ": epochs, batch_size, learning_rate and threads must be positive"};
  }
  if (!(c.weight_average_decay >= 0 && c.weight_average_decay < 1)) {
    return Error{w + ": weight_average_decay must be at least 0 (off) and below 1, is " +
                 std::to_string(c.weight_average_decay)};
  }
  if (!(c.pose_loss_weight >= 0 && c.pose_loss_weight <= 100)) {
    return Error{w + ": pose_loss_weight must be in [0, 100] (0: off), is " +
                 std::to_string(c.pose_loss_weight)};
  }
  if (!model::pose_head_input(c.pose_head_features)) {
    return Error{w + ": pose_head_features must be \"dada\", \"stem\" or \"pixels\", is \"" +
                 c.pose_head_features + "\""};
  }
  if (c.pose_head_layers < 1 || c.pose_head_layers > 4) {
    return Error{w + ": pose_head_layers must be 1 to 4, is " + std::to_string(c.pose_head_layers)};
  }
  if ((c.pose_head_features != "dada" || c.pose_head_layers != 1) && c.model.pose_stream) {
    return Error{w +
                 ": pose_head_features and pose_head_layers need model.pose_stream off (the "
                 "stream's head is the model's own)"};
  }
  if (c.pose_loss_weight > 0 && c.model.architecture != "dignet") {
    return Error{w + ": pose_loss_weight needs model.architecture \"dignet\" (the pose head " +
                 "reads DiG-Net's features), is \"" + c.model.architecture + "\""};
  }
  const PoseRouteTraining& p = c.pose_route;
  if (p.pose_epochs < 1 || p.frames_per_clip < 1 || p.pose_batch_clips < 1 ||
      p.temporal_epochs < 1 || p.temporal_batch < 1 || !(p.pose_learning_rate > 0) ||
      !(p.temporal_learning_rate > 0)) {
    return Error{w +
                 ": pose_route's epochs, frames_per_clip, batches and learning rates must be "
                 "positive"};
  }
  if (!(p.weight_decay >= 0) || !(p.keypoint_jitter >= 0)) {
    return Error{w + ": pose_route.weight_decay and pose_route.keypoint_jitter must be at least 0"};
  }
  if (c.margin.mu <= 0 || c.margin.rho0_m <= 0 || c.margin.lambda <= 0) {
    return Error{w + ": margin.mu, margin.rho0_m and margin.lambda must be positive"};
  }
  return c;
}

std::string train_config_to_json(const TrainConfig& c) {
  const AugmentConfig& a = c.augment;
  json j = {{"model", json::parse(model_config_to_json(c.model))},
            {"loss", c.loss},
            {"margin", margin_json(c.margin)},
            {"learn_margin", c.learn_margin},
            {"margin_warmup_epochs", c.margin_warmup_epochs},
            {"optimizer", c.optimizer},
            {"learning_rate", c.learning_rate},
            {"min_learning_rate", c.min_learning_rate},
            {"warmup_steps", c.warmup_steps},
            {"weight_decay", c.weight_decay},
            {"beta1", c.beta1},
            {"beta2", c.beta2},
            {"epochs", c.epochs},
            {"batch_size", c.batch_size},
            {"patience", c.patience},
            {"keep", c.keep},
            {"seed", c.seed},
            {"threads", c.threads},
            {"augment",
             {{"enabled", a.enabled},
              {"flip_probability", a.flip_probability},
              {"max_rotation_deg", a.max_rotation_deg},
              {"min_scale", a.min_scale},
              {"max_scale", a.max_scale},
              {"max_shift", a.max_shift},
              {"brightness", a.brightness},
              {"contrast", a.contrast},
              {"noise_sigma", a.noise_sigma}}}};
  // Written when off only, so that the configurations and checkpoints from before it read the same.
  if (!a.jitter_frames) j["augment"]["jitter_frames"] = false;
  if (c.weight_average_decay > 0) j["weight_average_decay"] = c.weight_average_decay;
  if (c.pose_loss_weight > 0) j["pose_loss_weight"] = c.pose_loss_weight;
  if (c.pose_head_features != "dada") j["pose_head_features"] = c.pose_head_features;
  if (c.pose_head_layers != 1) j["pose_head_layers"] = c.pose_head_layers;
  if (c.model.architecture == "pose-route") {
    const PoseRouteTraining& p = c.pose_route;
    j["pose_route"] = {{"pose_epochs", p.pose_epochs},
                       {"frames_per_clip", p.frames_per_clip},
                       {"pose_batch_clips", p.pose_batch_clips},
                       {"pose_learning_rate", p.pose_learning_rate},
                       {"temporal_epochs", p.temporal_epochs},
                       {"temporal_batch", p.temporal_batch},
                       {"temporal_learning_rate", p.temporal_learning_rate},
                       {"weight_decay", p.weight_decay},
                       {"keypoint_jitter", p.keypoint_jitter}};
  }
  return j.dump(2);
}

Result<TrainReport> train_model(const TrainConfig& config, const TrainRun& run) {
  const auto started = std::chrono::steady_clock::now();
  try {
    torch::set_num_threads(std::max(1, config.threads));
    const bool pose_route = config.model.architecture == "pose-route";
    const bool posed = config.pose_loss_weight > 0 || pose_route;
    auto train = load_caches(run.train_caches, config.model, run.train_selection, true, posed);
    if (!train) return Error{"--data: " + train.error().message};
    auto val = load_caches(run.val_caches, config.model, run.val_selection, false, pose_route);
    if (!val) return Error{"--val: " + val.error().message};
    if (pose_route) {
      if (!run.init.empty()) {
        return Error{"--init " + run.init.string() +
                     ": the pose route does not fine-tune; its stage 1 can be read from a file "
                     "(TrainRun::pose_network)"};
      }
      return model::train_pose_route(config, run, {train->clips, train->keypoints, train->labels},
                                     {val->clips, val->keypoints, val->labels});
    }

    auto created = GestureModel::create(config.model, config.seed);
    if (!created) return created.error();
    if (!run.init.empty()) {
      auto initial = GestureModel::load(run.init);
      if (!initial) return Error{"--init " + initial.error().message};
      ModelConfig without_stream = config.model;
      without_stream.pose_stream = false;
      if (config.model.pose_stream && !initial->config().pose_stream &&
          same_architecture(initial->config(), without_stream)) {
        // A pose stream joins a model without one: every tensor of the model is taken, the pose
        // head and stream start fresh, and the configuration's model is the one written.
        copy_shared_tensors(*initial->impl().net, *created->impl().net);
      } else {
        if (!same_architecture(initial->config(), config.model)) {
          return Error{"--init " + run.init.string() +
                       ": its architecture differs from the configuration's model"};
        }
        // The frames, flow and crops a model sees are the configuration's: fine-tuning may move
        // a model to another selection time weight, flow preset or camera-motion compensation,
        // and the model written records it.
        initial->impl().config.selection_time_weight = config.model.selection_time_weight;
        initial->impl().config.flow_preset = config.model.flow_preset;
        initial->impl().config.compensate_camera_motion = config.model.compensate_camera_motion;
        created = std::move(initial);
      }
    }
    GestureModel& gesture_model = *created;
    model::Classifier& net = gesture_model.impl().net;
    const bool rstdal = config.loss == "rstdal";
    model::RstdalLoss loss_fn(config.margin, config.model.cosine_scale,
                              rstdal && config.learn_margin);
    // Pose supervision's head learns with the network (its first parameter group).
    model::PoseHead pose_head = nullptr;
    const auto pose_input = model::pose_head_input(config.pose_head_features);
    if (!pose_input) {
      return Error{"pose_head_features: unknown value \"" + config.pose_head_features + "\""};
    }
    std::vector<torch::Tensor> learned = net->parameters();
    if (posed && !config.model.pose_stream) {
      pose_head = model::make_pose_head(*pose_input, model::to_options(config.model),
                                        static_cast<int>(train->keypoints.size(2)),
                                        config.pose_head_layers);
      for (const auto& p : pose_head->parameters()) learned.push_back(p);
    }
    std::vector<torch::optim::OptimizerParamGroup> groups;
    groups.emplace_back(learned);
    // The margin's own parameters learn ten times slower than the network.
    std::vector<torch::Tensor> margin_params;
    for (const auto& p : loss_fn->parameters()) {
      if (p.requires_grad()) margin_params.push_back(p);
    }
    std::unique_ptr<torch::optim::Optimizer> optimizer_owner;
    if (config.optimizer == "adamw") {
      optimizer_owner = std::make_unique<torch::optim::AdamW>(
          std::move(groups), torch::optim::AdamWOptions(config.learning_rate)
                                 .betas({config.beta1, config.beta2})
                                 .weight_decay(config.weight_decay));
      if (!margin_params.empty()) {
        optimizer_owner->add_param_group(torch::optim::OptimizerParamGroup(
            margin_params,
            std::make_unique<torch::optim::AdamWOptions>(config.learning_rate * 0.1)));
      }
    } else {
      optimizer_owner =
          std::make_unique<model::Lion>(std::move(groups), model::LionOptions(config.learning_rate)
                                                               .beta1(config.beta1)
                                                               .beta2(config.beta2)
                                                               .weight_decay(config.weight_decay));
      if (!margin_params.empty()) {
        optimizer_owner->add_param_group(torch::optim::OptimizerParamGroup(
            margin_params, std::make_unique<model::LionOptions>(config.learning_rate * 0.1)));
      }
    }
    torch::optim::Optimizer& optimizer = *optimizer_owner;
    // The network's own tensors (sharing its storage) and, when averaging, their average.
    const bool averaging = config.weight_average_decay > 0;
    std::vector<torch::Tensor> network = model::averaged_tensors(*net);
    std::vector<torch::Tensor> average;
    if (averaging) average = model::cloned(network);

    const fs::path checkpoint =
        run.checkpoint.empty() ? fs::path(run.out.string() + ".ckpt") : run.checkpoint;
    TrainReport report;
    report.train_clips = static_cast<int>(train->size());
    report.val_clips = static_cast<int>(val->size());
    report.best_val_loss = std::numeric_limits<double>::infinity();
    int first_epoch = 1;
    int bad_epochs = 0;
    double lowest_val_loss = std::numeric_limits<double>::infinity();  // for early stopping
    double earlier_seconds = 0;
    std::error_code ec;
    if (run.resume && fs::exists(checkpoint, ec)) {
      torch::serialize::InputArchive archive;
      archive.load_from(checkpoint.string());
      torch::serialize::InputArchive net_archive, optimizer_archive, loss_archive;
      archive.read("net", net_archive);
      archive.read("optimizer", optimizer_archive);
      archive.read("loss", loss_archive);
      net->load(net_archive);
      optimizer.load(optimizer_archive);
      loss_fn->load(loss_archive);
      if (pose_head) {
        torch::serialize::InputArchive pose_archive;
        archive.read("pose_head", pose_archive);
        pose_head->load(pose_archive);
      }
      if (averaging) {
        torch::serialize::InputArchive average_archive;
        archive.read("average", average_archive);
        for (std::size_t i = 0; i < average.size(); ++i) {
          average_archive.read(std::to_string(i), average[i], /*is_buffer=*/true);
        }
      }
      c10::IValue state_text;
      archive.read("state", state_text);
      const json state = json::parse(state_text.toStringRef());
      // A run may be extended or cut short on resume (epochs, patience) and given another number
      // of threads; anything else must match.
      json saved = state.at("config");
      json wanted = json::parse(train_config_to_json(config));
      for (const char* key : {"epochs", "patience", "threads"}) {
        saved.erase(key);
        wanted.erase(key);
      }
      if (saved != wanted) {
        return Error{checkpoint.string() +
                     ": the checkpoint was made with another configuration; remove it or "
                     "train without --resume"};
      }
      first_epoch = state.at("epoch").get<int>() + 1;
      bad_epochs = state.at("bad_epochs");
      report.best_epoch = state.at("best_epoch");
      report.best_val_loss = state.at("best_val_loss");
      report.best_val_accuracy = state.at("best_val_accuracy");
      report.early_stopped = state.at("early_stopped");
      lowest_val_loss = state.value("lowest_val_loss", report.best_val_loss);
      earlier_seconds = state.at("seconds");
      for (const json& e : state.at("epochs")) report.epochs.push_back(epoch_from_json(e));
      if (report.early_stopped) first_epoch = std::max(first_epoch, config.epochs + 1);
    }

    const int64_t n = train->size();
    const int64_t batches = (n + config.batch_size - 1) / config.batch_size;
    const int64_t total_steps = batches * config.epochs;
    for (int epoch = first_epoch; epoch <= config.epochs; ++epoch) {
      const auto epoch_started = std::chrono::steady_clock::now();
      torch::manual_seed(config.seed * 1000003ULL + static_cast<std::uint64_t>(epoch));
      const auto order = torch::randperm(n, torch::kLong);
      net->train();
      if (pose_head) pose_head->train();
      double loss_sum = 0, pose_error_sum = 0;
      int64_t correct = 0, seen = 0;
      double lr = config.learning_rate;
      for (int64_t b = 0; b < batches; ++b) {
        const int64_t start = b * config.batch_size;
        const auto index = order.narrow(0, start, std::min<int64_t>(config.batch_size, n - start));
        auto labels = train->labels.index_select(0, index);
        // The model's frames are drawn before the half-precision clips are widened to float.
        auto clips = model::sampled_frames(train->clips.index_select(0, index), config.model.frames,
                                           config.augment.enabled && config.augment.jitter_frames)
                         .to(torch::kFloat);
        torch::Tensor keypoints;
        if (posed) keypoints = train->keypoints.index_select(0, index);
        clips = model::augment_batch(clips, labels, config.augment, &keypoints);
        const model::ClassifierOutput out = net->forward(clips);
        const auto& cosine = out.cosine;
        torch::Tensor loss;
        if (rstdal) {
          const double progress = double(epoch - 1) + double(b) / double(batches);
          const double weight = config.margin_warmup_epochs > 0
                                    ? std::min(1.0, progress / config.margin_warmup_epochs)
                                    : 1.0;
          loss = loss_fn->forward(cosine, labels, train->distance.index_select(0, index),
                                  train->flow.index_select(0, index), weight);
        } else {
          loss = model::cosine_cross_entropy(cosine, labels, config.model.cosine_scale);
        }
        if (posed) {
          const auto predicted =
              pose_head ? pose_head->forward(model::pose_head_source(*pose_input, out, clips))
                        : out.keypoints;  // the model's own
          const auto pose_error = model::pose_loss(predicted, keypoints);
          loss = loss + config.pose_loss_weight * pose_error;
          pose_error_sum += pose_error.item<double>() * double(index.size(0));
        }
        optimizer.zero_grad();
        loss.backward();
        const int64_t step = int64_t(epoch - 1) * batches + b;
        lr = learning_rate_at(config, step, total_steps);
        auto& groups_now = optimizer.param_groups();
        groups_now[0].options().set_lr(lr);
        if (groups_now.size() > 1) groups_now[1].options().set_lr(lr * 0.1);
        optimizer.step();
        if (averaging) {
          model::update_average(average, network,
                                model::average_decay_at(config.weight_average_decay, step));
        }
        const int64_t count = index.size(0);
        loss_sum += loss.item<double>() * double(count);
        correct += (cosine.argmax(1) == labels).sum().item<int64_t>();
        seen += count;
        if (run.progress) {
          run.progress({epoch, config.epochs, static_cast<int>(b + 1), static_cast<int>(batches),
                        loss_sum / double(seen), double(correct) / double(seen)});
        }
      }
      // Validated, and saved when better, with the averaged weights in the network; the
      // network's own are back before the checkpoint.
      std::vector<torch::Tensor> own;
      if (averaging) {
        own = model::cloned(network);
        model::copy_into(network, average);
      }
      const Evaluation v = evaluate(net, *val, config.model.cosine_scale);
      EpochReport e;
      e.epoch = epoch;
      e.train_loss = loss_sum / double(seen);
      e.train_accuracy = double(correct) / double(seen);
      e.train_pose_error = pose_error_sum / double(seen);
      e.val_loss = v.loss;
      e.val_accuracy = v.accuracy;
      e.learning_rate = lr;
      e.margin = loss_fn->current();
      e.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_started).count();
      report.epochs.push_back(e);
      if (is_better(config.keep, v, report)) {
        report.best_val_loss = v.loss;
        report.best_val_accuracy = v.accuracy;
        report.best_epoch = epoch;
        if (Status s = gesture_model.save(run.out); !s) return s.error();
      }
      if (averaging) model::copy_into(network, own);
      if (v.loss < lowest_val_loss) {
        lowest_val_loss = v.loss;
        bad_epochs = 0;
      } else {
        ++bad_epochs;
      }
      report.early_stopped = bad_epochs >= config.patience;

      // Checkpoint after every epoch: model, optimizer, margin and the run's state.
      json state = {
          {"config", json::parse(train_config_to_json(config))},
          {"epoch", epoch},
          {"bad_epochs", bad_epochs},
          {"best_epoch", report.best_epoch},
          {"best_val_loss", report.best_val_loss},
          {"best_val_accuracy", report.best_val_accuracy},
          {"lowest_val_loss", lowest_val_loss},
          {"early_stopped", report.early_stopped},
          {"seconds",
           earlier_seconds +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()},
          {"epochs", json::array()}};
      for (const EpochReport& r : report.epochs) state["epochs"].push_back(epoch_json_of(r));
      torch::serialize::OutputArchive archive, net_archive, optimizer_archive, loss_archive;
      net->save(net_archive);
      optimizer.save(optimizer_archive);
      loss_fn->save(loss_archive);
      archive.write("net", net_archive);
      archive.write("optimizer", optimizer_archive);
      archive.write("loss", loss_archive);
      if (pose_head) {
        torch::serialize::OutputArchive pose_archive;
        pose_head->save(pose_archive);
        archive.write("pose_head", pose_archive);
      }
      if (averaging) {
        torch::serialize::OutputArchive average_archive;
        for (std::size_t i = 0; i < average.size(); ++i) {
          average_archive.write(std::to_string(i), average[i], /*is_buffer=*/true);
        }
        archive.write("average", average_archive);
      }
      archive.write("state", c10::IValue(state.dump()));
      const fs::path partial = checkpoint.string() + ".partial";
      archive.save_to(partial.string());
      fs::rename(partial, checkpoint, ec);
      if (ec) return Error{checkpoint.string() + ": " + ec.message()};
      if (run.epoch_done) run.epoch_done(e);
      if (report.early_stopped) break;
    }
    if (report.best_epoch == 0) return Error{"training produced no model"};
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    report.total_seconds = earlier_seconds + report.seconds;
    return report;
  } catch (const std::exception& e) {
    return Error{"training failed: " + first_line(e.what())};
  }
}

}  // namespace digfleet::perception
