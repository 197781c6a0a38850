#pragma once
// The DiG-Net gesture classifier behind a torch-free interface: create one from a configuration,
// load and save model files, and classify clip tensors. libtorch stays inside the library.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/clip_tensor.hpp"

namespace digfleet::perception {

inline constexpr int kClassCount = 13;

// The classifier networks a model file can hold: DiG-Net, the baselines of the paper's
// comparison table (an I3D-style inflated 3-D CNN, an X3D-style efficient 3-D CNN, a
// TimeSformer-style divided space-time transformer, a single-frame 2-D CNN), and the pose route
// (a pose network reads the keypoints in every frame, a temporal network classifies their
// trajectories; trained in two stages, TrainConfig::pose_route).
inline constexpr std::array<const char*, 3> kStems = {"basic", "deep", "strided"};
inline constexpr std::array<const char*, 6> kArchitectures = {
    "dignet", "i3d", "x3d", "timesformer", "frame-cnn", "pose-route"};

// Architecture (paper section 2.5) and its ablation switches (paper table tab:Ablation). The
// baselines read frames, size, input_pool, stem_channels (their base width), graph_channels,
// heads and transformer_layers (the TimeSformer's), embedding, dropout and cosine_scale; the pose
// route frames, size, pose_network_width, use_flow, motion_rgb, flow_gain, embedding, dropout
// and cosine_scale.
struct ModelConfig {
  std::string architecture = "dignet";  // one of kArchitectures
  int frames = 8;                       // T: representative frames per window
  int size = 64;                        // S: crop side (pixels)
  int input_pool = 1;                   // the clip is average-pooled by this factor first (1 or 2)
  int stem_downsample = 4;  // the stem's strided convolutions reach S / input_pool / this (4, 8)
  int stem_channels = 32;   // channels after the 3-D stem (at S/4)
  // DiG-Net's stem: "basic", two strided 3x3 convolutions and a temporal one; "deep", a 3x3x3
  // convolution first, a 3x3 one at each scale before its stride, and a 3x3x3 one last;
  // "strided", the deep stem with half the channels at S/2 and no 3x3 convolution there (the
  // first two convolutions both strided), for full-resolution input (input_pool 1) at about
  // the cost of the deep stem on input pooled by 2.
  std::string stem = "basic";
  int graph_channels = 64;  // channels of the graph nodes (at T/2 x S/8 x S/8)
  int dada_blocks = 2;      // successive DADA modules
  int ray_half_taps = 2;    // K: ray taps k in [-K, K] (eq. 1)
  // DADA's learned ray step alpha at the start: tap k samples k alpha / z feature pixels along
  // the flow, z the depth in units of 30 m clamped at 0.25 (7.5 m). At 1, near people's taps
  // start 4 and 8 pixels out, on feature maps 8 pixels wide for the shipped input.
  double dada_ray_step = 1.0;
  int stg_blocks = 2;          // spatio-temporal graph blocks
  int transformer_layers = 2;  // Graph Transformer encoder layers
  int heads = 4;               // attention heads
  int laplacian_dims = 8;      // Laplacian eigenvectors in the positional encoding
  int embedding = 64;          // dimension of the normalized embedding e
  double dropout = 0.2;        // after the Graph Transformer encoder
  double cosine_scale = 16.0;  // s: logits are s <e, theta_j>
  bool use_dada = true;
  bool use_stg = true;
  bool use_transformer = true;
  bool use_flow = true;  // false: the flow channels are zeroed at the input (an ablation)
  // true: the RGB channels minus their mean over the window's frames, so that what stays still
  // (background, clothing, the resting body) cancels and the moving arm remains.
  bool motion_rgb = false;
  // The flow channels (crop pixels per frame, a far arm moves well under one) are multiplied by
  // this at the input, to the RGB channels' unit scale.
  double flow_gain = 1.0;
  // The frame selection the model's training caches were made with (FrameSelectionConfig::
  // time_weight): the weight of a frame's position in time beside its appearance. A front end
  // that feeds the model selects a window's frames with it.
  double selection_time_weight = 1.0;
  // The DIS preset of the flow channels the model's training caches were made with
  // (ClipTensorConfig::flow_preset); a front end that feeds the model computes flow with it.
  FlowPreset flow_preset = FlowPreset::kMedium;
  // Whether the model's training caches had the camera's motion taken out of their crops
  // (CameraMotionConfig::compensate; front_end_for). The run-time front ends (the streaming
  // recognizer, eval) take it out of shaking windows whatever this says, unless told not to.
  bool compensate_camera_motion = false;
  // DiG-Net only: a second stream reads the performer's keypoints off the features after the
  // DADA blocks (a heatmap per keypoint and frame, a soft arg-max) and classifies their
  // trajectories with temporal convolutions, as the pose oracle does; the two streams' cosines
  // are averaged. Train it with pose supervision (TrainConfig::pose_loss_weight) so that the
  // keypoints are the performer's.
  bool pose_stream = false;
  // The pose route only: the pose network's channels at S/2 (twice that at S/4, four times at
  // S/8).
  int pose_network_width = 48;
};

struct Prediction {
  int label = -1;           // arg max class id
  double confidence = 0.0;  // its probability
  std::array<double, kClassCount> probabilities{};
};

// How predict() classifies a clip.
struct InferenceOptions {
  // Also classify each clip's mirror image (flipped left to right, flow u negated) and return the
  // mean of the two, the mirror's move-left and move-right swapped. Training flips clips in the
  // same way, so the mirror is a second view of the same gesture; it costs a second forward pass.
  bool mirror = false;
};

class GestureModel {
 public:
  // A freshly initialized model (weights from the seed).
  static Result<GestureModel> create(const ModelConfig& config, std::uint64_t seed);
  // Loads a model file written by save(); a wrong, truncated or foreign file is an error that
  // names the file.
  static Result<GestureModel> load(const std::filesystem::path& file);
  Status save(const std::filesystem::path& file) const;

  // Classifies clip tensors (inference mode, no gradients). Tensors must match frames and size.
  Result<std::vector<Prediction>> predict(const std::vector<ClipTensor>& clips,
                                          const InferenceOptions& options = {}) const;
  Result<Prediction> predict(const ClipTensor& clip, const InferenceOptions& options = {}) const;

  const ModelConfig& config() const;
  std::int64_t parameter_count() const;

  GestureModel(GestureModel&&) noexcept;
  GestureModel& operator=(GestureModel&&) noexcept;
  ~GestureModel();

  struct Impl;  // holds the torch module; the trainer reaches it through model/model_impl.hpp
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  explicit GestureModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Threads libtorch uses for one operation (its default can be 1 on Debian's build).
void set_inference_threads(int threads);

// The JSON form of a configuration (model files and model cards carry it).
std::string model_config_to_json(const ModelConfig& config);
Result<ModelConfig> model_config_from_json(const std::string& text, const std::string& source);

}  // namespace digfleet::perception
