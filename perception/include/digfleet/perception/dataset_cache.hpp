#pragma once
// The training cache behind `digfleet preprocess`: every clip of a dataset turned into its clip
// tensor once, stored compactly (float16), in parallel, resumable after an interruption.

#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/perception/front_end.hpp"

namespace digfleet::perception {

enum class BoxSource {
  kTruth,     // the generator's ground-truth boxes (an oracle crop, for training)
  kDetector,  // the detector given in CacheOptions, through the tracker (as at run time)
};

struct CacheOptions {
  std::filesystem::path data;  // dataset folder with manifest.jsonl
  std::filesystem::path out;   // cache folder (default: data / "cache")
  BoxSource boxes = BoxSource::kTruth;
  std::shared_ptr<PersonDetector> detector;  // for kDetector: shared by the threads in turn
  // For kDetector, preferred to `detector`: makes one detector per thread, so detection runs in
  // parallel (detectors keep per-image state and are not thread-safe).
  std::function<Result<std::shared_ptr<PersonDetector>>()> detector_factory;
  std::string detector_name;  // recorded in cache.json (a cache from another detector is redone)
  // The detector's model and settings (for example its model file's hash and its thresholds),
  // recorded too when given: a cache from another model or setting is redone.
  std::string detector_setup;
  FrontEndConfig front_end;
  // A sub-window of each clip instead of the whole clip (frames window_start ..
  // window_start + window_frames - 1; 0 frames: to the end): the windows of the stability score.
  int window_start = 0;
  int window_frames = 0;
  // Only the manifest's first clips (0: all); the cache is the one a manifest of just those
  // lines would give.
  int max_clips = 0;
  // Map the dataset's ground-truth poses (DATA/poses.f32, written by `digfleet synth`) into each
  // clip's crops, for pose supervision in training (TrainConfig::pose_loss_weight).
  bool poses = false;
  int threads = 1;
};

struct CacheSummary {
  int clips = 0;      // in the manifest
  int written = 0;    // made by this run
  int reused = 0;     // already complete from an earlier run
  int discarded = 0;  // cached by an earlier run from another manifest or front end, redone
  int nobody = 0;     // clips with nobody in view: in the index with "file": null, "nobody": true
  long long bytes = 0;
  double seconds = 0;
};

// One cached clip as read back.
struct CachedClip {
  ClipTensor tensor;
  int label_id = -1;
  double distance_m = 0;  // ground truth from the manifest
  // With CacheOptions::poses: the performer's keypoints (core's PoseKeypoint) in each tensor
  // frame's crop, [frame][keypoint][x, y], -1 at the crop's left or top edge and +1 at its right
  // or bottom edge (grid_sample's coordinates), NaN where unknown. Empty otherwise.
  int keypoint_count = 0;
  std::vector<float> keypoints;
};

// The keypoints of a tensor frame in its crop's coordinates (CachedClip::keypoints) from the
// window frame's pose track, `xy` holding x, y for `count` keypoints in frame pixels. Pure.
std::vector<float> keypoints_in_crop(const float* xy, int count, const cv::Rect2d& square);

// What a cache's tensors depend on (the manifest's text, the box source and every front-end
// setting), as the JSON `build_cache` keeps in CACHE/cache.json. A cache whose record differs is
// rebuilt rather than silently reused.
std::string cache_fingerprint(const std::string& manifest_text, const CacheOptions& options);

// The person box of each of a clip's first `frames` frames from its manifest entry (`boxes`:
// [x, y, w, h] in image pixels, or null where the person is out of view).
std::vector<std::optional<cv::Rect2d>> manifest_boxes(const nlohmann::json& entry,
                                                      std::size_t frames);

// One clip with a tensor in a cache's index (CACHE/index.jsonl, written by build_cache).
struct CacheIndexEntry {
  std::filesystem::path file;  // the clip's tensor file, CACHE/NNNNNN.dgc
  int label_id = -1;           // -1 where the index has none
};
// The clips of a cache with a tensor, in the index's order; those with nobody in view are left
// out. An error names the index file, and the line for a malformed one.
Result<std::vector<CacheIndexEntry>> read_cache_index(const std::filesystem::path& cache);

using CacheProgress = std::function<void(int done, int total)>;
Result<CacheSummary> build_cache(const CacheOptions& options, const CacheProgress& progress = {});
Result<CachedClip> read_cached_clip(const std::filesystem::path& file);

}  // namespace digfleet::perception
