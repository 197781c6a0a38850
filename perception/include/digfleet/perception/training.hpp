#pragma once
// Training DiG-Net on cached clip tensors (`digfleet preprocess`): RSTDAL or cross-entropy,
// the Lion optimizer with warm-up and cosine annealing, the paper's augmentations, early stopping
// on the validation loss, checkpoints and resume, a fixed seed.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/gesture_model.hpp"

namespace digfleet::perception {

// RSTDAL's margin (eq. 5); the paper's hyper-parameters are the defaults.
struct MarginParameters {
  double mu = 0.1;       // 1/m: saturation rate of the distance term
  double rho0_m = 16.0;  // m: reference distance of the non-linear term Q
  double lambda = 0.2;   // 1/px: saturation rate of the motion term
  double gamma1 = 0.4;
  double gamma2 = 0.5;
  double gamma3 = 0.2;
};

struct AugmentConfig {
  bool enabled = true;
  double flip_probability = 0.5;  // horizontal flip; swaps move-left and move-right
  double max_rotation_deg = 10.0;
  double min_scale = 0.9;
  double max_scale = 1.15;
  double max_shift = 0.1;     // fraction of the crop's half side (random crop)
  double brightness = 0.25;   // added to the standardized RGB, uniform in +-
  double contrast = 0.25;     // RGB multiplied by 1 + uniform in +-
  double noise_sigma = 0.05;  // Gaussian noise on the standardized RGB
  // Training caches with more frames than the model takes (preprocess --frames): the frames cut
  // into the model's number of equal segments and one drawn at random from each, anew each time
  // a clip is seen (TSN's segment sampling); each segment's middle frame when off (and always for
  // validation).
  bool jitter_frames = true;
};

// The pose route's two stages (ModelConfig::architecture "pose-route"), each with AdamW and a
// cosine annealed learning rate. Stage 1 trains the pose network alone on the cached frames and
// the generator's keypoints (pose_loss, with the training's augmentations moving and mirroring
// the keypoints with the pixels); stage 2 the temporal network on the keypoints the trained pose
// network reads from every frame of the training clips (cross-entropy on the scaled cosines,
// mirrored clips and Gaussian jitter as augmentations), keeping the epoch most accurate on the
// validation clips. The configuration's epochs, learning_rate, optimizer, loss and margin do not
// apply.
struct PoseRouteTraining {
  int pose_epochs = 20;
  int frames_per_clip = 4;  // of each clip's frames in a stage-1 step (drawn at random)
  int pose_batch_clips = 16;
  double pose_learning_rate = 2e-3;  // peak
  int temporal_epochs = 60;
  int temporal_batch = 64;
  double temporal_learning_rate = 2e-3;  // peak
  double weight_decay = 1e-4;            // both stages (AdamW's, decoupled)
  double keypoint_jitter = 0.01;         // stage 2's noise on the keypoints, crop half-widths
};

struct TrainConfig {
  ModelConfig model;
  std::string loss = "rstdal";  // "rstdal" or "cross-entropy"
  MarginParameters margin;
  bool learn_margin = true;      // mu, rho0 and lambda learnable
  int margin_warmup_epochs = 2;  // the margin ramps from 0 to full over these epochs
  // "lion" (the paper's) or "adamw" (the control the paper's choice is measured against).
  std::string optimizer = "lion";
  double learning_rate = 1e-3;      // peak learning rate
  double min_learning_rate = 1e-5;  // the end of the cosine annealing
  int warmup_steps = 100;           // linear learning-rate warm-up
  double weight_decay = 0.05;       // decoupled (Lion scales it by the learning rate)
  double beta1 = 0.9;
  double beta2 = 0.99;
  int epochs = 30;
  int batch_size = 16;
  int patience = 6;  // early stopping: epochs without a better validation loss
  // Which validation figure picks the model that is kept: "val-loss", or "val-accuracy" (ties go
  // to the lower loss). The cosine logits grow confident as training goes on, so the loss can
  // rise on the clips still wrong while the accuracy climbs; early stopping stays on the loss.
  std::string keep = "val-loss";
  // Polyak averaging: above 0 (0.999, say), validation and the saved model use an exponential
  // moving average of the weights, this much of it kept at each step (warmed up from
  // (1 + step) / (10 + step)), while training goes on with the network's own; 0 is off.
  double weight_average_decay = 0;
  // Pose supervision: above 0, a head that reads the performer's keypoints off DiG-Net's features
  // is trained beside the classifier, its mean L1 error (in crop half-widths) weighed by this in
  // the loss. Needs caches made with `digfleet preprocess --poses` of model.frames frames; the
  // head is dropped with the training (the model file does not hold it). 0 is off.
  double pose_loss_weight = 0;
  // Where the pose head reads: "dada", DiG-Net's features after its DADA blocks (S / input_pool /
  // stem_downsample a side: 8 x 8 for the shipped model); "stem", the stem's features at half
  // the pooled crop's side (16 x 16), before its last stride, their supervision reaching the stem
  // only; or "pixels", the clip's own frames through a strided convolution of the head's own
  // (model::kPixelPoseChannels at half the crop's side), which sends no gradient into DiG-Net.
  // The head's error at "dada" follows none of the hands' motion (bench_pose_head_error).
  std::string pose_head_features = "dada";
  // The pose head's 3x3 convolutions (1 to 4): those after the first are residual and dilated
  // 2, 4 and 8 feature pixels.
  int pose_head_layers = 1;
  PoseRouteTraining pose_route;  // with model.architecture "pose-route" only
  AugmentConfig augment;
  std::uint64_t seed = 1;
  int threads = 2;
};

// Reads a JSON configuration; every key is optional, an unknown key is an error naming it.
// "base": FILE (relative to this file's folder) makes it a change to another configuration: its
// keys are merged over the base's, objects key by key (JSON merge patch), bases of bases too.
Result<TrainConfig> load_train_config(const std::filesystem::path& file);
// The same from JSON text; errors name `source`.
Result<TrainConfig> parse_train_config(const std::string& text, const std::string& source);
std::string train_config_to_json(const TrainConfig& config);

struct EpochReport {
  int epoch = 0;  // 1-based
  double train_loss = 0;
  double train_accuracy = 0;
  double val_loss = 0;  // cosine cross-entropy (no margin), comparable across epochs
  double val_accuracy = 0;
  double learning_rate = 0;  // at the end of the epoch
  double seconds = 0;
  MarginParameters margin;  // learned values after the epoch
  // With pose supervision: the pose head's mean L1 error over the epoch's training batches (crop
  // half-widths: 0.1 is 3.2 pixels of a 64-pixel crop); 0 without.
  double train_pose_error = 0;
};

// A pose route's stage-1 epoch: the pose network's mean L1 error (crop half-widths) over the
// epoch's training batches and over every frame of the validation clips.
struct PoseEpochReport {
  int epoch = 0;  // 1-based
  double train_error = 0;
  double val_error = 0;
  double seconds = 0;
};

struct TrainReport {
  // The pose route's: its stage-2 (temporal network) epochs; those of stage 1 in pose_epochs.
  std::vector<EpochReport> epochs;
  std::vector<PoseEpochReport> pose_epochs;  // empty when stage 1 was read from a file
  double keypoint_reading_seconds = 0;       // the pose route's: reading the clips' keypoints
  int best_epoch = 0;
  double best_val_loss = 0;
  double best_val_accuracy = 0;
  bool early_stopped = false;
  int train_clips = 0;
  int val_clips = 0;
  double seconds = 0;        // this run's wall-clock time (a resumed run adds to the earlier ones)
  double total_seconds = 0;  // including the runs before a resume
};

struct TrainProgress {
  int epoch = 0;
  int epochs = 0;
  int batch = 0;
  int batches = 0;
  double loss = 0;      // running mean over the epoch
  double accuracy = 0;  // running mean over the epoch
};

// Which clips of the caches a run uses (all by default): a class subset, at most so many clips of
// given classes, at most so many in all. The clips are visited in an order shuffled with `seed`
// and kept while the limits allow, so a subset is a fixed random draw; kept clips stay in cache
// order.
struct ClipSelection {
  std::vector<int> labels;             // label ids kept (empty: every label)
  std::map<int, int> per_label_limit;  // label id -> at most this many of its clips
  int max_clips = 0;                   // at most this many in all (0: no limit)
  std::uint64_t seed = 1;
};

// Indices, increasing, of the clips `selection` keeps, given every clip's label id. Pure.
std::vector<int> select_clips(const std::vector<int>& labels, const ClipSelection& selection);

struct TrainRun {
  std::vector<std::filesystem::path> train_caches;  // folders made by `digfleet preprocess`
  std::vector<std::filesystem::path> val_caches;
  std::filesystem::path out;         // the best model (by validation loss)
  std::filesystem::path checkpoint;  // default: out + ".ckpt"
  bool resume = false;               // continue from the checkpoint if there is one
  // Fine-tuning: start from this model file's weights (same architecture as config.model)
  // instead of the seed's initialization; optimizer, schedule and early stopping start afresh.
  std::filesystem::path init;
  ClipSelection train_selection;  // the training clips used (learning curves, few-shot)
  ClipSelection val_selection;
  // The pose route: its stage-1 network is read from this file (written by an earlier run
  // beside its model, as out + ".pose-network.pt") instead of trained. Without it, a run with
  // `resume` reads its own stage-1 file when there is one.
  std::filesystem::path pose_network;
  std::function<void(const TrainProgress&)> progress;
  std::function<void(const EpochReport&)> epoch_done;
  std::function<void(const PoseEpochReport&)> pose_epoch_done;
};

Result<TrainReport> train_model(const TrainConfig& config, const TrainRun& run);

}  // namespace digfleet::perception
