#pragma once
// The recognizer's front end, end to end: a window of frames -> representative frames ->
// person boxes (detector + tracker) -> clip tensor. `StreamingFrontEnd` keeps the last n frames
// of a live source and emits a clip tensor every `stride` frames, for cameras and for the
// paper's stability metric over long videos.

#include <deque>
#include <map>
#include <memory>
#include <optional>

#include "digfleet/perception/camera_motion.hpp"
#include "digfleet/perception/clip_tensor.hpp"
#include "digfleet/perception/frame_selection.hpp"
#include "digfleet/perception/person_detector.hpp"
#include "digfleet/perception/person_search.hpp"
#include "digfleet/perception/tracker.hpp"

namespace digfleet::perception {

struct FrontEndConfig {
  FrameSelectionConfig selection;  // r = 8 representative frames
  ClipTensorConfig tensor;         // S = 64 crops
  bool steady_boxes = true;        // detected boxes made steady over the window (steady_boxes())
  // The camera's shake taken out of the crops: the steady line fitted in the scene's coordinates
  // and each flow partner cropped where the scene moved (camera_motion.hpp). Off by default:
  // a model learns the crops its caches were made with (model.compensate_camera_motion).
  CameraMotionConfig camera_motion;
  // How the person is searched for and tracked over the representative frames: the tracker,
  // the region misses before a whole-frame search, and which detection a track starts on (its
  // motion measured against the frame the flow pairs with).
  PersonSearchConfig search;
};

// Stage timings of one clip tensor (milliseconds), for the benchmark.
struct FrontEndTimings {
  double selection_ms = 0;
  double detection_ms = 0;
  double tensor_ms = 0;  // crops, flow, depth
};

// What a stream carries from one window to the next (windows overlap: a window of 84 frames
// every 4 shares 80 frames with the one before).
struct WindowMemory {
  // The person's last tracked box. A window that starts with a known box skips the whole-frame
  // search of its first frame; the window's last tracked box is written back (left as it was
  // when the window found nobody).
  std::optional<cv::Rect2d> last_seen;
  // The number in the stream of the window's first frame; the caller sets it for each window.
  long first_frame = 0;
  // What the searches of earlier windows found, by frame number: a frame that a later window
  // selects again is not searched again. Searches that found nobody are not kept (the frame is
  // searched again), nor frames older than the current window.
  std::map<long, std::vector<Detection>> detections;
  // The representative frames' crops and flow, reused by later windows (CropMemory).
  CropMemory crops;
  // The camera's offset at each of the window's frames (camera_offsets()), when the caller
  // measured them: a stream measures each frame once, as it comes. Empty, or not one per frame:
  // the window's are measured when FrontEndConfig::camera_motion asks for them.
  std::vector<cv::Point2d> camera_offsets;
};

// Builds one clip tensor from a whole window. The detector runs on the representative frames
// only; the tracker keeps the box stable across them and bridges misses. Each frame is searched
// around the person's last box first, and whole when nobody was tracked or the person has been
// missed there `region_misses_before_whole_frame` times in a row.
// `memory`, when given, carries the last box and the frames' detections from one window of a
// stream to the next (WindowMemory).
Result<ClipTensor> window_to_tensor(const std::vector<cv::Mat>& window, PersonDetector& detector,
                                    const FrameEmbedder& embedder, const FrontEndConfig& config,
                                    FrontEndTimings* timings = nullptr,
                                    WindowMemory* memory = nullptr);

// The same from the window's frame features (the embedder's vectors for the window, which a
// stream computes from the thumbnails it keeps); `timings->selection_ms` is then K-means alone.
Result<ClipTensor> window_to_tensor(const std::vector<cv::Mat>& window,
                                    const std::vector<std::vector<float>>& features,
                                    PersonDetector& detector, const FrontEndConfig& config,
                                    FrontEndTimings* timings = nullptr,
                                    WindowMemory* memory = nullptr);

// Known boxes (the generator's, one per window frame) as the front end would crop them: kept at
// the representative frames only, and made steady over them when `steady` (steady_boxes(), in
// the scene's coordinates when the camera's offsets are given: steady_boxes_in_scene()), as
// window_to_tensor does with the tracked ones. (pure)
std::vector<std::optional<cv::Rect2d>> representative_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes, const std::vector<int>& representative,
    bool steady, std::span<const cv::Point2d> camera_offsets = {});

// A window's tensor at known boxes (the generator's, one per window frame) in place of detection
// and tracking: its frames selected, its boxes made steady and the camera's motion taken out as
// window_to_tensor does with the tracked ones. `camera_offsets`, one per window frame, when the
// caller measured them (empty: measured here when `config` asks for them).
Result<ClipTensor> known_boxes_to_tensor(const std::vector<cv::Mat>& window,
                                         const std::vector<std::optional<cv::Rect2d>>& boxes,
                                         const FrameEmbedder& embedder,
                                         const FrontEndConfig& config,
                                         std::span<const cv::Point2d> camera_offsets = {});

// The camera's offsets for a window as the front end uses them: none when `config` does not
// compensate the camera's motion, the window's measured ones otherwise.
std::vector<cv::Point2d> window_camera_offsets(const std::vector<cv::Mat>& window,
                                               const FrontEndConfig& config);

struct StreamingConfig {
  int window_frames = 84;  // n
  int stride = 4;          // a tensor every `stride` frames once the window is full
  FrontEndConfig front_end;
  // A frame that an earlier window cropped is not cropped again, nor its flow computed, when
  // its square has moved and resized by at most this many crop pixels (CropMemory); 0: only
  // for the identical square, every tensor as its window alone would give it.
  double crop_reuse_tolerance_px = 0.5;
};

class StreamingFrontEnd {
 public:
  StreamingFrontEnd(std::shared_ptr<PersonDetector> detector, StreamingConfig config = {});
  struct Output {
    double time_s = 0;  // time of the window's last frame
    Result<ClipTensor> tensor;
  };
  // Adds a frame; returns a tensor (or the reason there is none, e.g. no person) when one is due.
  std::optional<Output> push(const cv::Mat& bgr, double time_s);
  // What the stream carries across its windows (for the benchmark's counts).
  const WindowMemory& memory() const { return memory_; }

 private:
  std::shared_ptr<PersonDetector> detector_;
  StreamingConfig config_;
  std::deque<cv::Mat> window_;
  std::deque<cv::Mat> thumbnails_;  // AppearanceMotionEmbedder's, one per window frame
  // With FrontEndConfig::camera_motion: each window frame's measured scene shift from the frame
  // before it (pixels), and the last frame as the measurement sees it.
  std::deque<cv::Point2d> scene_shifts_;
  cv::Mat last_motion_image_;
  long frames_seen_ = 0;
  WindowMemory memory_;  // the person's last box and the frames' detections, across windows
};

}  // namespace digfleet::perception
