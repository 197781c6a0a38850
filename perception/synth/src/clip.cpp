#include "digfleet/synth/clip.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace digfleet::synth {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kDistanceStrata = 7;

Level random_level(Rng& rng) {
  const double u = rng.uniform();
  return u < 0.4    ? Level::kNone
         : u < 0.65 ? Level::kMild
         : u < 0.85 ? Level::kModerate
                    : Level::kSevere;
}

Lighting random_lighting(Rng& rng, Environment environment) {
  const double u = rng.uniform();
  if (is_indoor(environment))
    return u < 0.8 ? Lighting::kIndoorControlled : Lighting::kSuddenChange;
  return u < 0.4   ? Lighting::kBrightSunlight
         : u < 0.8 ? Lighting::kOvercast
                   : Lighting::kSuddenChange;
}

int frame_at(double t_s, double fps, int frames, bool round_up) {
  const double f = t_s * fps;
  const int i = static_cast<int>(round_up ? std::ceil(f - 1e-9) : std::floor(f + 1e-9));
  return std::clamp(i, 0, frames - 1);
}

Segment segment_of(Gesture gesture, const GestureTiming& timing, double offset_s, double fps,
                   int frames) {
  Segment s;
  s.label = gesture;
  s.onset_frame = frame_at(offset_s + timing.raise_start_s, fps, frames, false);
  s.start_frame = frame_at(offset_s + timing.active_start_s, fps, frames, true);
  s.end_frame = frame_at(offset_s + timing.active_end_s, fps, frames, false);
  s.offset_frame = frame_at(offset_s + timing.lower_end_s, fps, frames, true);
  return s;
}

}  // namespace

Gesture window_label(const std::vector<Segment>& segments, int first, int count,
                     double min_coverage) {
  Gesture best = Gesture::kNull;
  double best_share = 0;
  for (const Segment& s : segments) {
    const int length = s.end_frame - s.start_frame + 1;
    if (length <= 0) continue;
    const int overlap =
        std::min(s.end_frame, first + count - 1) - std::max(s.start_frame, first) + 1;
    const double share = static_cast<double>(std::max(0, overlap)) / length;
    if (share > best_share) {
      best_share = share;
      best = s.label;
    }
  }
  return best_share >= min_coverage ? best : Gesture::kNull;
}

std::vector<Segment> window_segments(const std::vector<Segment>& segments, int first, int count) {
  std::vector<Segment> out;
  const int last = count - 1;
  for (Segment s : segments) {
    if (s.offset_frame < first || s.onset_frame > first + last) continue;
    for (int* frame : {&s.onset_frame, &s.start_frame, &s.end_frame, &s.offset_frame}) {
      *frame = std::clamp(*frame - first, 0, last);
    }
    out.push_back(s);
  }
  return out;
}

std::string_view split_name(Split split) {
  switch (split) {
    case Split::kTrain:
      return "train";
    case Split::kVal:
      return "val";
    case Split::kTest:
      return "test";
  }
  return "train";
}

std::optional<Split> parse_split(std::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "val") return Split::kVal;
  if (name == "test") return Split::kTest;
  return std::nullopt;
}

int split_performer_base(Split split) {
  return 1000 * static_cast<int>(split);
}
int split_performer_pool(Split split) {
  return split == Split::kTrain ? 48 : 12;
}

Result<MocapLibrary> MocapLibrary::load(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    return Error{folder.string() + ": mocap folder not found"};
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return Error{folder.string() + ": no .bvh files in the mocap folder"};
  MocapLibrary library;
  for (const auto& file : files) {
    auto clip = load_bvh(file);
    if (!clip) return clip.error();
    library.clips_.push_back(std::make_shared<const BvhClip>(std::move(clip).value()));
  }
  return library;
}

Result<ClipPlan> plan_clip(const ClipRequest& r, const MocapLibrary* mocap) {
  if (!(r.min_distance_m > 0) || !(r.max_distance_m >= r.min_distance_m)) {
    return Error{"min distance " + std::to_string(r.min_distance_m) +
                 " m must be > 0 and <= max distance " + std::to_string(r.max_distance_m) + " m"};
  }
  if (r.sequence_length != 0 && (r.sequence_length < 3 || r.sequence_length > 5)) {
    return Error{"sequence length must be 3, 4 or 5 gestures (got " +
                 std::to_string(r.sequence_length) + ")"};
  }
  if (!(r.fps > 0) || r.frames < 1) return Error{"fps must be > 0 and frames >= 1"};
  if (r.cut_frames < 0 || (r.cut_frames > 0 && r.sequence_length == 0)) {
    return Error{"a cut window (" + std::to_string(r.cut_frames) +
                 " frames) needs a sequence and a positive length"};
  }
  if (r.lighting && r.environment && is_indoor(*r.environment) &&
      (*r.lighting == Lighting::kBrightSunlight || *r.lighting == Lighting::kOvercast)) {
    return Error{"lighting '" + std::string(lighting_name(*r.lighting)) +
                 "' needs an outdoor environment, not '" +
                 std::string(environment_name(*r.environment)) + "'"};
  }
  ClipPlan plan;
  plan.request = r;
  plan.clip_seed =
      derive_seed(derive_seed(r.seed, 0x5B117ull + static_cast<std::uint64_t>(r.split)),
                  static_cast<std::uint64_t>(r.index));
  Rng rng(plan.clip_seed);
  const int performer =
      split_performer_base(r.split) + rng.uniform_int(0, split_performer_pool(r.split) - 1);
  plan.actor.traits = performer_traits(performer);
  plan.actor.skeleton = make_skeleton(plan.actor.traits);
  const PerformerTraits& traits = plan.actor.traits;

  const Gesture isolated = r.gesture.value_or(static_cast<Gesture>(r.index % kGestureCount));
  if (r.distance_m) {
    plan.distance_m = *r.distance_m;
  } else if (r.sequence_length == 0) {
    // Stratified: over successive rounds of 13 clips every class visits every distance stratum.
    const int round = r.index / kGestureCount;
    const int stratum = (round * 3 + static_cast<int>(isolated)) % kDistanceStrata;
    plan.distance_m = r.min_distance_m + (r.max_distance_m - r.min_distance_m) *
                                             (stratum + rng.uniform()) / kDistanceStrata;
  } else {
    plan.distance_m = rng.uniform(r.min_distance_m, r.max_distance_m);
  }

  // Environment and conditions.
  if (r.environment) {
    plan.environment = *r.environment;
  } else if (r.lighting &&
             (*r.lighting == Lighting::kBrightSunlight || *r.lighting == Lighting::kOvercast)) {
    plan.environment = static_cast<Environment>(rng.uniform_int(2, kEnvironmentCount - 1));
  } else if (r.lighting && *r.lighting == Lighting::kIndoorControlled) {
    plan.environment = static_cast<Environment>(rng.uniform_int(0, 1));
  } else {
    plan.environment = static_cast<Environment>(rng.uniform_int(0, kEnvironmentCount - 1));
  }
  plan.conditions.lighting = r.lighting.value_or(random_lighting(rng, plan.environment));
  plan.conditions.clutter = r.clutter.value_or(random_level(rng));
  plan.conditions.degradation = r.degradation.value_or(random_level(rng));
  plan.conditions.sensor = r.sensor.value_or(random_level(rng));
  plan.conditions.camera_shake = rng.bernoulli(0.4);
  // Scene seeds carry the split in their high bits: no scene is shared between splits.
  plan.scene_seed =
      ((static_cast<std::uint64_t>(r.split) + 1) << 48) ^ (rng.next_u64() & 0xFFFFFFFFFFFFull);

  // Camera: a robot's, 0.4 to 1.6 m above the floor, tilted towards the person's chest.
  const double camera_height = rng.uniform(0.4, 1.6);
  plan.camera_pose.position = {0, camera_height, 0};
  plan.camera_pose.pitch_rad = std::clamp(
      std::atan2(camera_height - 0.6 * traits.height_m, plan.distance_m) + rng.normal(0, 0.03),
      -0.3, 0.3);
  const double half_view =
      plan.distance_m * std::tan(0.5 * r.intrinsics.horizontal_fov_deg * kPi / 180.0);
  const double lateral = rng.uniform(-1, 1) * std::max(0.0, 0.5 * half_view - 0.6);
  const Vec3 position{lateral, 0, plan.distance_m};
  plan.facing_offset_deg = rng.uniform(-35, 35);

  const double duration_s = r.frames / r.fps;
  if (r.sequence_length == 0) {
    GestureStyle style = random_gesture_style(isolated, traits, rng, duration_s);
    if (r.null_activity) style.null_activity = *r.null_activity;
    plan.label = std::string(gesture_name(isolated));
    plan.label_id = static_cast<int>(isolated);
    plan.performing_arm = style.arm;
    plan.speed = style.speed;
    plan.frames = r.frames;
    plan.actor.placement = {position, facing_yaw(position, plan.camera_pose.position) +
                                          plan.facing_offset_deg * kPi / 180};
    if (isolated == Gesture::kNull) {
      plan.activity = "null:" + std::string(null_activity_name(style.null_activity));
      if (style.null_activity == NullActivity::kWalkingAcross) {
        // Walk across the view, through the chosen point at mid-clip.
        const double direction = rng.bernoulli(0.5) ? 1.0 : -1.0;
        const double pace = style.walking_speed_mps;
        plan.actor.placement.position = position - Vec3{direction * pace * duration_s * 0.5, 0, 0};
        plan.actor.placement.yaw_rad = std::atan2(direction, 0.0);
        plan.facing_offset_deg = direction * 90;
        if (mocap != nullptr && !mocap->empty()) {
          const auto& clips = mocap->clips();
          const auto& clip = clips[rng.uniform_int(0, static_cast<int>(clips.size()) - 1)];
          auto motion =
              MocapMotion::create(clip, plan.actor.skeleton, rng.uniform(0, clip->duration_s()));
          if (!motion) return motion.error();
          plan.actor.motion = *motion;
          plan.activity += ":mocap:" + std::filesystem::path(clip->source).filename().string();
        } else {
          plan.activity += ":procedural";
        }
      } else if (style.null_activity == NullActivity::kWavingToSomeoneElse) {
        // Waving at someone off to the side: the body turns away from the camera.
        plan.facing_offset_deg = (style.arm == Side::kLeft ? -1.0 : 1.0) * rng.uniform(35, 70);
        plan.actor.placement.yaw_rad =
            facing_yaw(position, plan.camera_pose.position) + plan.facing_offset_deg * kPi / 180;
      }
      plan.segments.push_back({Gesture::kNull, 0, plan.frames - 1, 0, plan.frames - 1});
    } else {
      plan.activity = "gesture";
      plan.repetitions = is_static_gesture(isolated) ? 0 : style.repetitions;
      plan.segments.push_back(
          segment_of(isolated, gesture_timing(isolated, style), 0.0, r.fps, plan.frames));
    }
    if (!plan.actor.motion)
      plan.actor.motion = std::make_shared<GestureMotion>(plan.actor.skeleton, isolated, style);
  } else {
    // A sequence: null gaps of idle standing between gestures.
    auto sequence = std::make_shared<SequenceMotion>();
    GestureStyle idle = random_gesture_style(Gesture::kNull, traits, rng, 4.0);
    idle.null_activity = NullActivity::kStanding;
    auto standing = std::make_shared<GestureMotion>(plan.actor.skeleton, Gesture::kNull, idle);
    double t = rng.uniform(0.5, 1.0);
    sequence->append(0.0, standing);
    std::vector<std::pair<Gesture, std::pair<GestureTiming, double>>> parts;
    const Side arm = rng.bernoulli(0.85) ? traits.dominant_arm : opposite(traits.dominant_arm);
    for (int k = 0; k < r.sequence_length; ++k) {
      // Any non-null class, never the same twice in a row (a repeat would read as one long
      // gesture).
      Gesture g = static_cast<Gesture>(rng.uniform_int(0, kGestureCount - 3));
      if (!parts.empty() && static_cast<int>(g) >= static_cast<int>(parts.back().first)) {
        g = static_cast<Gesture>(static_cast<int>(g) + 1);
      }
      GestureStyle style = random_gesture_style(g, traits, rng, 4.0);
      style.arm = arm;
      style.idle_seed = idle.idle_seed;
      style.start_s = 0.05;
      auto motion = std::make_shared<GestureMotion>(plan.actor.skeleton, g, style);
      const GestureTiming timing = motion->timing();
      sequence->append(t, motion);
      parts.push_back({g, {timing, t}});
      t += timing.lower_end_s + 0.05;
      sequence->append(t, standing);
      t += rng.uniform(0.8, 2.0);
      if (!plan.label.empty()) plan.label += ",";
      plan.label += gesture_name(g);
    }
    plan.frames = static_cast<int>(std::ceil(t * r.fps));
    for (const auto& [g, timing] : parts) {
      plan.segments.push_back(segment_of(g, timing.first, timing.second, r.fps, plan.frames));
    }
    plan.performing_arm = arm;
    plan.activity = "sequence";
    if (r.cut_frames > 0) {
      // One window of the sequence; drawn last, so that the sequence is the uncut one's.
      if (r.cut_frames > plan.frames) {
        return Error{"a window of " + std::to_string(r.cut_frames) + " frames is longer than the " +
                     std::to_string(plan.frames) + "-frame sequence"};
      }
      plan.first_frame = rng.uniform_int(0, plan.frames - r.cut_frames);
      const Gesture label = window_label(plan.segments, plan.first_frame, r.cut_frames);
      plan.sequence = plan.label;
      plan.label = std::string(gesture_name(label));
      plan.label_id = static_cast<int>(label);
      plan.segments = window_segments(plan.segments, plan.first_frame, r.cut_frames);
      plan.frames = r.cut_frames;
      plan.activity = "sequence-window";
    }
    plan.actor.placement = {position, facing_yaw(position, plan.camera_pose.position) +
                                          plan.facing_offset_deg * kPi / 180};
    plan.actor.motion = sequence;
  }
  return plan;
}

namespace {
FrameRenderer make_renderer(const ClipPlan& plan) {
  SceneRequest scene;
  scene.environment = plan.environment;
  scene.lighting = plan.conditions.lighting;
  scene.seed = plan.scene_seed;
  scene.keep_clear_until_m = plan.distance_m + 2.0;
  scene.clear_line_x = plan.actor.placement.position.x();
  const bool walking = plan.activity.find("walking") != std::string::npos;
  scene.keep_clear_half_width_m = walking ? 2.0 + 0.5 * 1.6 * plan.frames / plan.request.fps : 1.8;
  if (walking) scene.clear_line_x = 0.0;
  RendererOptions options;
  options.frame_period_s = 1.0 / plan.request.fps;
  return FrameRenderer(make_scene(scene), Camera(plan.request.intrinsics, plan.camera_pose),
                       plan.conditions, plan.clip_seed, options);
}
}  // namespace

Status render_clip(const ClipPlan& plan, const FrameSink& sink) {
  FrameRenderer renderer = make_renderer(plan);
  const std::array<Actor, 1> actors = {plan.actor};
  for (int i = 0; i < plan.frames; ++i) {
    const int k = plan.first_frame + i;  // in the motion's timeline
    const RenderedFrame frame = renderer.render(actors, k / plan.request.fps, k);
    if (Status status = sink(i, frame); !status) return status;
  }
  return Status::success();
}

RenderedFrame render_clip_frame(const ClipPlan& plan, int frame_index) {
  FrameRenderer renderer = make_renderer(plan);
  const std::array<Actor, 1> actors = {plan.actor};
  const int k = plan.first_frame + frame_index;
  return renderer.render(actors, k / plan.request.fps, k);
}

}  // namespace digfleet::synth
