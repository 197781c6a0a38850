#pragma once
// The dataset writer behind `digfleet synth`: clips as videos OpenCV decodes, manifest.jsonl with
// the keys of DESIGN.md, and a contact-sheet preview.

#include <filesystem>
#include <functional>
#include <optional>

#include "digfleet/synth/clip.hpp"

namespace digfleet::synth {

struct DatasetOptions {
  std::filesystem::path out;  // output folder; must be empty or absent unless force
  int clips = 26;
  std::uint64_t seed = 1;
  Split split = Split::kTrain;
  double min_distance_m = 2.0;
  double max_distance_m = 30.0;
  int sequence_length = 0;  // 0: isolated clips; 3..5: sequences of that many gestures
  int cut_frames = 0;       // with sequences: one window of this many frames from each (0: all)
  bool force = false;       // write into a non-empty folder, replacing our own files
  std::optional<Environment> environment;
  std::optional<Lighting> lighting;
  std::optional<Level> clutter;
  std::optional<Level> degradation;
  std::optional<Level> sensor;
  std::optional<Gesture> gesture;   // only this class (isolated clips)
  std::filesystem::path mocap_dir;  // BVH walking captures for null clips; empty: procedural gait
  int threads = 1;                  // clips rendered in parallel; output does not depend on it
  int jpeg_quality = 80;            // of the MJPEG video stream (libjpeg scale)
  CameraIntrinsics intrinsics;
  double fps = 21.0;
  int frames = 84;
};

// Checks options before anything is written; the error names the flag at fault.
Status validate_dataset_options(const DatasetOptions& options);

// The request behind clip `index` of a dataset written with these options: planning it again
// gives the clip that was written. Pure.
ClipRequest dataset_clip_request(const DatasetOptions& options, int index);

struct DatasetSummary {
  int clips = 0;
  long long frames = 0;
  long long bytes = 0;  // video bytes written
  double seconds = 0;   // wall-clock time
  std::filesystem::path manifest;
};

using ProgressCallback = std::function<void(int done, int total)>;
Result<DatasetSummary> write_dataset(const DatasetOptions& options,
                                     const ProgressCallback& progress = {});

// The dataset's pose tracks (poses.f32 in options.out: every clip's ground-truth 2-D keypoints,
// frame_pose.hpp), planned again from the options; the manifest already there must be theirs
// (as many lines, the same labels and performers), else an error names the first line that
// differs. write_dataset() writes them too; this adds them to a dataset written before it did.
Status write_dataset_poses(const DatasetOptions& options);

// A contact sheet: every class (rows) at several distances (columns), each cell the full frame
// with an enlarged crop of the person at native pixels, so a person can look at it.
struct PreviewOptions {
  std::vector<double> distances_m = {3, 10, 20, 30};
  std::uint64_t seed = 7;
  int cell_width_px = 320;
  std::filesystem::path mocap_dir;
};
Status write_preview(const std::filesystem::path& png, const PreviewOptions& options);

}  // namespace digfleet::synth
