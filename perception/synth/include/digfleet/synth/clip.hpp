#pragma once
// One synthetic clip: a plan (who performs what, where, seen how) drawn from a seed, and the
// rendering of its frames. The dataset writer and the preview are users of this.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/synth/bvh.hpp"
#include "digfleet/synth/renderer.hpp"

namespace digfleet::synth {

enum class Split : int { kTrain, kVal, kTest };
std::string_view split_name(Split split);
std::optional<Split> parse_split(std::string_view name);
// Performer ids of a split: disjoint ranges, so no performer appears in two splits.
int split_performer_base(Split split);
int split_performer_pool(Split split);

// Real walking captures for the null class, loaded once and shared by every clip.
class MocapLibrary {
 public:
  // Loads every *.bvh in a folder (sorted by name); an empty or missing folder gives an error.
  static Result<MocapLibrary> load(const std::filesystem::path& folder);
  const std::vector<std::shared_ptr<const BvhClip>>& clips() const { return clips_; }
  bool empty() const { return clips_.empty(); }

 private:
  std::vector<std::shared_ptr<const BvhClip>> clips_;
};

// What to draw from: fixed choices override the random ones.
struct ClipRequest {
  std::uint64_t seed = 1;  // dataset seed
  int index = 0;           // clip index within the dataset
  Split split = Split::kTrain;
  double min_distance_m = 2.0;
  double max_distance_m = 30.0;
  int sequence_length = 0;  // 0: an isolated 4 s clip; 3..5: a sequence of that many gestures
  std::optional<Gesture> gesture;    // isolated clips: default balances classes by index
  std::optional<double> distance_m;  // default: stratified over [min, max] by index
  std::optional<Environment> environment;
  std::optional<Lighting> lighting;
  std::optional<Level> clutter;
  std::optional<Level> degradation;
  std::optional<Level> sensor;
  std::optional<NullActivity> null_activity;
  CameraIntrinsics intrinsics;
  double fps = 21.0;
  int frames = 84;  // isolated clips; sequences are as long as their gestures
  // Sequences: 0 for the whole sequence; N for one window of N frames cut from it at a random
  // frame, as a streaming recognizer sees it (the end of one gesture, a pause, the start of the
  // next), labelled by window_label.
  int cut_frames = 0;
};

struct Segment {
  Gesture label = Gesture::kNull;
  int start_frame = 0;   // first frame of the active interval
  int end_frame = 0;     // last frame of the active interval (inclusive)
  int onset_frame = 0;   // the arm starts to rise
  int offset_frame = 0;  // the arm is back at rest
};

// The label a window of `count` frames from `first` should get in a stream: the gesture whose
// active interval it covers the largest share of, when that share is at least `min_coverage`;
// null otherwise (a pause, or a gesture only begun or only ending). Segments are in the source's
// frame numbers. (pure)
Gesture window_label(const std::vector<Segment>& segments, int first, int count,
                     double min_coverage = 0.5);
// The segments that overlap a window, in the window's frame numbers and clipped to it. (pure)
std::vector<Segment> window_segments(const std::vector<Segment>& segments, int first, int count);

struct ClipPlan {
  ClipRequest request;
  std::uint64_t clip_seed = 0;
  std::uint64_t scene_seed = 0;
  std::string label;  // class name, or the sequence's names joined by ','
  int label_id = -1;  // class id; -1 for sequences
  double distance_m = 0;
  Environment environment = Environment::kIndoorRoom;
  Conditions conditions;
  Actor actor;
  Side performing_arm = Side::kRight;
  std::string activity;  // e.g. "gesture", "null:talking", "null:walking-across:mocap:07_03.bvh"
  double speed = 1.0;
  int repetitions = 0;
  double facing_offset_deg = 0;
  CameraPose camera_pose;
  int frames = 84;       // frames rendered
  int first_frame = 0;   // the first one's index in the motion's timeline (a cut window's start)
  std::string sequence;  // a cut window's whole sequence, its names joined by ','
  std::vector<Segment> segments;
};

// Draws a clip plan. `mocap` may be null or empty: walking then uses a procedural gait.
Result<ClipPlan> plan_clip(const ClipRequest& request, const MocapLibrary* mocap);

// Renders every frame of a plan in order; the sink gets each frame and the performer's box.
// A sink that returns an error stops rendering and that error is returned.
using FrameSink = std::function<Status(int frame_index, const RenderedFrame& frame)>;
Status render_clip(const ClipPlan& plan, const FrameSink& sink);

// Renders one frame of a plan at a frame index of the clip (the preview and tests use it).
RenderedFrame render_clip_frame(const ClipPlan& plan, int frame_index);

}  // namespace digfleet::synth
