#pragma once
// What DiG-Net sees (paper section 2.4): the person cropped from each representative frame with
// the paper's extension of b/a pixels, resized to S x S; optical flow (DIS) to the next frame in
// the same crop; and a depth channel from the pinhole distance estimate.

#include <array>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet::perception {

struct CropConfig {
  int size_px = 64;  // S: the crop is resized to S x S (224 in the paper)
  // a: the box grows by b / a pixels on every side (b = its diagonal). At 10 the person fills
  // about 85 % of the crop's height: at 30 m that is 27 of 64 pixels instead of 21 with a = 4.
  double user_to_image_ratio = 10;
};

// The square crop rectangle around a box: side max(w, h) + 2 b / a, centred on the box. It may
// extend past the image; crop_square() pads with the border. Pure.
cv::Rect2d extended_square(const cv::Rect2d& box, double user_to_image_ratio);

// Crops (replicating the border where the square leaves the image) and resizes to S x S.
cv::Mat crop_square(const cv::Mat& image, const cv::Rect2d& square, int size_px);

struct DepthConfig {
  double focal_px = 554.256;      // camera focal length (pixels): 640 px over 60 degrees
  double person_height_m = 1.70;  // body-height prior
};

// Distance from the box height by the pinhole model, d = f H / h (metres). Pure.
double estimate_distance_m(const cv::Rect2d& box, const DepthConfig& config);

// OpenCV's DIS presets. On a 128 x 128 crop (S = 64 supersampled twice), one core: about 2.7 ms
// a field at medium (finest level at half the crop's resolution, 25 descent iterations), 0.6 ms
// at fast and 0.25 ms at ultrafast (finest level at a quarter, fewer iterations; ultrafast
// without the variational refinement).
enum class FlowPreset { kUltrafast, kFast, kMedium };
inline constexpr std::array<FlowPreset, 3> kFlowPresets = {FlowPreset::kUltrafast,
                                                           FlowPreset::kFast, FlowPreset::kMedium};
// "ultrafast", "fast" or "medium". Pure.
const char* flow_preset_name(FlowPreset preset);
// The preset of that name; nothing for any other name. Pure.
std::optional<FlowPreset> parse_flow_preset(std::string_view name);
// "ultrafast, fast, medium", for messages. Pure.
std::string flow_preset_names();

struct ClipTensorConfig {
  CropConfig crop;
  DepthConfig depth;
  double depth_scale_m = 30.0;  // the depth channel holds z / depth_scale
  // Flow runs from a representative frame to the frame `flow_gap_frames` later (and is divided
  // by the gap: the channels stay in crop pixels per frame). Adjacent frames move a far arm by a
  // fraction of a pixel, below what DIS resolves; a gap of 3 frames (0.1 s at 30 fps) does not.
  int flow_gap_frames = 3;
  // Flow is computed on crops this many times S and area-averaged down to S x S: DIS needs
  // texture its 8-pixel patches can hold.
  int flow_supersample = 2;
  // DIS's preset: how hard it works for each flow field (docs/results.md, "A cheaper flow").
  FlowPreset flow_preset = FlowPreset::kMedium;
};

// T x 6 x S x S floats: R, G, B (standardized over the clip), flow u, v (crop pixels per frame),
// depth z / depth_scale. Plus what RSTDAL needs: the estimated distance and the mean flow
// magnitude xi.
struct ClipTensor {
  static constexpr int kChannels = 6;
  int frames = 0;
  int size = 0;
  std::vector<float> data;  // [t][c][y][x]
  double distance_m = 0;    // median over the frames
  double mean_flow_px = 0;  // xi: mean flow magnitude in the crops
  // Where each tensor frame came from: its frame's index in the window, and the square cropped
  // from it (frame pixels). The training cache maps ground-truth poses into the crops with them.
  std::vector<int> window_frames;
  std::vector<cv::Rect2d> squares;
  float& at(int t, int c, int y, int x) {
    return data[((static_cast<std::size_t>(t) * kChannels + c) * size + y) * size + x];
  }
  float at(int t, int c, int y, int x) const {
    return data[((static_cast<std::size_t>(t) * kChannels + c) * size + y) * size + x];
  }
};

// The error of a window in which nobody was found (no box in any representative frame).
inline constexpr const char* kNobodyInWindow = "clip tensor: no person was found in the window";

// The crops and flow that a stream's earlier windows computed, by frame number in the stream.
// Windows overlap (84 frames every 4 share 80) and K-means picks many of the same frames again,
// but the steady boxes are a line fitted over each window and move a little with it: a frame's
// crop and flow are reused when its square has moved and resized by at most `tolerance_px`
// pixels of the S x S crop since they were computed, and computed again otherwise.
struct CropMemory {
  double tolerance_px = 0;  // 0: reused only for the identical square (the tensor is unchanged)
  struct Entry {
    cv::Rect2d square;  // frame pixels
    long partner = 0;   // the flow's other frame (stream number)
    cv::Mat crop;       // S x S BGR
    cv::Mat flow;       // S x S, two channels (DIS pixels at the flow's scale, not yet per frame)
  };
  std::map<long, Entry> frames;
  long reused = 0, computed = 0;  // frames, since the memory was made
};

// Builds the tensor from a window of frames, the representative frame indices into it, and the
// person box for each window frame (tracked; frames without a box borrow the nearest one).
// `memory`, when given, keeps each representative frame's crop and flow for the next windows of
// a stream, whose first frame is number `first_frame` in it; entries before it are dropped.
// `camera_offsets`, when given (one per window frame, camera_offsets()), moves each flow
// partner's crop with the scene, so that the flow holds what moved in the scene and not the
// camera's shake.
Result<ClipTensor> build_clip_tensor(const std::vector<cv::Mat>& window,
                                     const std::vector<int>& representative,
                                     const std::vector<std::optional<cv::Rect2d>>& boxes,
                                     const ClipTensorConfig& config = {},
                                     CropMemory* memory = nullptr, long first_frame = 0,
                                     std::span<const cv::Point2d> camera_offsets = {});

// Whether a crop made at square `made` serves for square `wanted`: the corners and the side
// differ by at most `tolerance_px` pixels of an S x S crop. Pure.
bool square_within_tolerance(const cv::Rect2d& made, const cv::Rect2d& wanted, int size_px,
                             double tolerance_px);

}  // namespace digfleet::perception
