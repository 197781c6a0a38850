#include "digfleet/synth/dataset.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "digfleet/synth/frame_pose.hpp"
#include "mjpeg_avi.hpp"

namespace digfleet::synth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double round2(double v) {
  return std::round(v * 100.0) / 100.0;
}

// A number for messages: "40" or "2.5", not "40.000000".
std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

// Clip videos this writer names: <split>_<6 digits>.avi.
bool is_our_clip(const fs::path& file) {
  const std::string name = file.filename().string();
  for (const char* split : {"train_", "val_", "test_"}) {
    const std::string prefix = split;
    if (name.size() == prefix.size() + 10 && name.rfind(prefix, 0) == 0 &&
        name.substr(name.size() - 4) == ".avi" &&
        std::all_of(name.begin() + static_cast<long>(prefix.size()), name.end() - 4,
                    [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; })) {
      return true;
    }
  }
  return false;
}

std::string video_name(Split split, int index) {
  char name[64];
  std::snprintf(name, sizeof(name), "clips/%s_%06d.avi", std::string(split_name(split)).c_str(),
                index);
  return name;
}

}  // namespace

ClipRequest dataset_clip_request(const DatasetOptions& o, int index) {
  ClipRequest r;
  r.seed = o.seed;
  r.index = index;
  r.split = o.split;
  r.min_distance_m = o.min_distance_m;
  r.max_distance_m = o.max_distance_m;
  r.sequence_length = o.sequence_length;
  r.cut_frames = o.cut_frames;
  r.gesture = o.gesture;
  r.environment = o.environment;
  r.lighting = o.lighting;
  r.clutter = o.clutter;
  r.degradation = o.degradation;
  r.sensor = o.sensor;
  r.intrinsics = o.intrinsics;
  r.fps = o.fps;
  r.frames = o.frames;
  return r;
}

namespace {

json manifest_entry(const ClipPlan& plan, const std::string& video,
                    const std::vector<PersonBox>& boxes) {
  json boxes_json = json::array(), clipped = json::array();
  for (const PersonBox& b : boxes) {
    if (b.visible) {
      boxes_json.push_back({round2(b.x), round2(b.y), round2(b.width), round2(b.height)});
    } else {
      boxes_json.push_back(nullptr);
    }
    clipped.push_back(b.visible && b.clipped);
  }
  json segments = json::array();
  for (const Segment& s : plan.segments) {
    segments.push_back({{"label", std::string(gesture_name(s.label))},
                        {"label_id", static_cast<int>(s.label)},
                        {"start_frame", s.start_frame},
                        {"end_frame", s.end_frame},
                        {"onset_frame", s.onset_frame},
                        {"offset_frame", s.offset_frame}});
  }
  const CameraPose& cam = plan.camera_pose;
  json entry = {{"video", video},
                {"label", plan.label},
                {"label_id", plan.label_id},
                {"distance_m", round2(plan.distance_m)},
                {"environment", std::string(environment_name(plan.environment))},
                {"lighting", std::string(lighting_name(plan.conditions.lighting))},
                {"clutter", std::string(level_name(plan.conditions.clutter))},
                {"degradation", std::string(level_name(plan.conditions.degradation))},
                {"sensor", std::string(level_name(plan.conditions.sensor))},
                {"camera_shake", plan.conditions.camera_shake},
                {"performer", plan.actor.traits.id},
                {"performer_height_m", round2(plan.actor.traits.height_m)},
                {"handedness", std::string(side_name(plan.performing_arm))},
                {"activity", plan.activity},
                {"speed", round2(plan.speed)},
                {"repetitions", plan.repetitions},
                {"facing_deg", round2(plan.facing_offset_deg)},
                {"camera",
                 {{"height_m", round2(cam.position.y())},
                  {"pitch_deg", round2(cam.pitch_rad * 180.0 / 3.141592653589793)},
                  {"hfov_deg", plan.request.intrinsics.horizontal_fov_deg},
                  {"width", plan.request.intrinsics.width_px},
                  {"height", plan.request.intrinsics.height_px}}},
                {"split", std::string(split_name(plan.request.split))},
                {"fps", plan.request.fps},
                {"frames", plan.frames},
                {"seed", plan.request.seed},
                {"index", plan.request.index},
                {"scene_seed", plan.scene_seed},
                {"segments", segments},
                {"boxes", boxes_json},
                {"box_clipped", clipped}};
  if (plan.request.cut_frames > 0) {
    entry["first_frame"] = plan.first_frame;  // in the sequence the window was cut from
    entry["sequence"] = plan.sequence;
  }
  return entry;
}

}  // namespace

Status validate_dataset_options(const DatasetOptions& o) {
  if (o.clips < 1) return Error{"--clips must be at least 1 (got " + std::to_string(o.clips) + ")"};
  if (!(o.min_distance_m > 0))
    return Error{"--min-distance must be > 0 m (got " + number_text(o.min_distance_m) + ")"};
  if (o.min_distance_m > o.max_distance_m) {
    return Error{"--min-distance " + number_text(o.min_distance_m) + " m is above --max-distance " +
                 number_text(o.max_distance_m) + " m"};
  }
  if (o.max_distance_m > 80)
    return Error{"--max-distance must be at most 80 m (got " + number_text(o.max_distance_m) + ")"};
  if (o.sequence_length != 0 && (o.sequence_length < 3 || o.sequence_length > 5)) {
    return Error{"--sequence must be 3, 4 or 5 (got " + std::to_string(o.sequence_length) + ")"};
  }
  if (o.sequence_length != 0 && o.gesture)
    return Error{"--gesture cannot be combined with --sequence"};
  if (o.cut_frames < 0 || (o.cut_frames > 0 && o.sequence_length == 0)) {
    return Error{"--cut-frames " + std::to_string(o.cut_frames) +
                 " needs --sequence and a positive length"};
  }
  if (o.threads < 1) return Error{"--threads must be at least 1"};
  if (o.jpeg_quality < 1 || o.jpeg_quality > 100) return Error{"--jpeg-quality must be in 1..100"};
  if (!(o.fps > 0)) return Error{"--fps must be > 0"};
  if (o.frames < 1) return Error{"--frames must be at least 1"};
  if (o.intrinsics.width_px < 16 || o.intrinsics.height_px < 16 ||
      o.intrinsics.horizontal_fov_deg <= 1 || o.intrinsics.horizontal_fov_deg >= 170) {
    return Error{"--width/--height must be >= 16 px and --hfov in (1, 170) degrees"};
  }
  if (o.lighting && o.environment && is_indoor(*o.environment) &&
      (*o.lighting == Lighting::kBrightSunlight || *o.lighting == Lighting::kOvercast)) {
    return Error{"--lighting " + std::string(lighting_name(*o.lighting)) +
                 " needs an outdoor --environment, not " +
                 std::string(environment_name(*o.environment))};
  }
  if (o.out.empty()) return Error{"--out is required"};
  std::error_code ec;
  if (fs::exists(o.out, ec)) {
    if (!fs::is_directory(o.out, ec))
      return Error{"--out " + o.out.string() + ": exists and is not a folder"};
    if (!o.force && !fs::is_empty(o.out, ec)) {
      return Error{"--out " + o.out.string() +
                   ": folder is not empty (use --force to write into it)"};
    }
  } else {
    // Can the folder be made? Walk up to the first existing ancestor and require a writable folder.
    fs::path parent = fs::absolute(o.out, ec).parent_path();
    while (!parent.empty() && !fs::exists(parent, ec)) parent = parent.parent_path();
    if (parent.empty() || !fs::is_directory(parent, ec)) {
      return Error{"--out " + o.out.string() + ": cannot be created (an ancestor is not a folder)"};
    }
  }
  if (!o.mocap_dir.empty() && !fs::is_directory(o.mocap_dir, ec)) {
    return Error{"--mocap " + o.mocap_dir.string() + ": folder not found"};
  }
  return Status::success();
}

Result<DatasetSummary> write_dataset(const DatasetOptions& o, const ProgressCallback& progress) {
  if (Status status = validate_dataset_options(o); !status) return status.error();
  std::optional<MocapLibrary> mocap;
  if (!o.mocap_dir.empty()) {
    auto library = MocapLibrary::load(o.mocap_dir);
    if (!library) return Error{"--mocap: " + library.error().message};
    mocap = std::move(library).value();
  }
  // Plan every clip before writing anything, so a bad plan writes nothing.
  std::vector<ClipPlan> plans;
  plans.reserve(o.clips);
  for (int i = 0; i < o.clips; ++i) {
    auto plan = plan_clip(dataset_clip_request(o, i), mocap ? &*mocap : nullptr);
    if (!plan) return plan.error();
    plans.push_back(std::move(plan).value());
  }
  std::error_code ec;
  if (o.force) {
    // Replace our own earlier output (clip videos and the manifest), so no stale clip outlives
    // the manifest; every other file in the folder is left alone.
    for (const auto& entry : fs::directory_iterator(o.out / "clips", ec)) {
      if (is_our_clip(entry.path())) fs::remove(entry.path(), ec);
    }
    ec.clear();
    fs::remove(o.out / "manifest.jsonl", ec);
    ec.clear();
    fs::remove(o.out / "poses.f32", ec);
    ec.clear();
  }
  fs::create_directories(o.out / "clips", ec);
  if (ec) return Error{"--out " + o.out.string() + ": cannot create folder: " + ec.message()};
  const fs::path probe = o.out / ".write-probe";
  if (!std::ofstream(probe)) return Error{"--out " + o.out.string() + ": folder is not writable"};
  fs::remove(probe, ec);

  const auto started = std::chrono::steady_clock::now();
  std::vector<std::string> lines(plans.size());
  std::vector<long long> bytes(plans.size(), 0);
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  std::optional<Error> failure;
  auto worker = [&] {
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= static_cast<int>(plans.size())) return;
      {
        std::lock_guard lock(mutex);
        if (failure) return;
      }
      const ClipPlan& plan = plans[i];
      const std::string name = video_name(o.split, i);
      const fs::path path = o.out / name;
      const auto& in = plan.request.intrinsics;
      auto writer =
          MjpegAviWriter::open(path, in.width_px, in.height_px, plan.request.fps, o.jpeg_quality);
      if (!writer) {
        std::lock_guard lock(mutex);
        failure = writer.error();
        return;
      }
      std::vector<PersonBox> boxes;
      const Status status = render_clip(plan, [&](int, const RenderedFrame& frame) {
        boxes.push_back(frame.boxes.at(0));
        return (*writer)->write(frame.image);
      });
      const Status closed = (*writer)->close();
      if (!status || !closed) {
        std::lock_guard lock(mutex);
        failure = !status ? status.error() : closed.error();
        return;
      }
      bytes[i] = static_cast<long long>(fs::file_size(path, ec));
      lines[i] = manifest_entry(plan, name, boxes).dump();
      const int finished = done.fetch_add(1) + 1;
      if (progress) {
        std::lock_guard lock(mutex);
        progress(finished, static_cast<int>(plans.size()));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min(o.threads, o.clips); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) return *failure;

  // The manifest appears whole or not at all.
  const fs::path manifest = o.out / "manifest.jsonl";
  const fs::path partial = o.out / "manifest.jsonl.partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    for (const auto& line : lines) out << line << '\n';
    if (!out) return Error{partial.string() + ": write failed"};
  }
  fs::rename(partial, manifest, ec);
  if (ec) return Error{manifest.string() + ": " + ec.message()};
  if (Status poses = write_pose_tracks(o.out / "poses.f32", plans_pose_tracks(plans)); !poses)
    return poses.error();

  DatasetSummary summary;
  summary.clips = static_cast<int>(plans.size());
  for (const auto& p : plans) summary.frames += p.frames;
  for (long long b : bytes) summary.bytes += b;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  summary.manifest = manifest;
  return summary;
}

Status write_dataset_poses(const DatasetOptions& o) {
  std::optional<MocapLibrary> mocap;
  if (!o.mocap_dir.empty()) {
    auto library = MocapLibrary::load(o.mocap_dir);
    if (!library) return Error{"--mocap: " + library.error().message};
    mocap = std::move(library).value();
  }
  const fs::path manifest_path = o.out / "manifest.jsonl";
  std::ifstream manifest(manifest_path);
  if (!manifest) return Error{"--out " + o.out.string() + ": no manifest.jsonl"};
  std::vector<ClipPlan> plans;
  std::string line;
  while (std::getline(manifest, line)) {
    if (line.empty()) continue;
    const int i = static_cast<int>(plans.size());
    const std::string where = manifest_path.string() + ":" + std::to_string(i + 1);
    auto plan = plan_clip(dataset_clip_request(o, i), mocap ? &*mocap : nullptr);
    if (!plan) return Error{where + ": " + plan.error().message};
    try {
      const json entry = json::parse(line);
      if (entry.at("label").get<std::string>() != plan->label ||
          entry.at("performer").get<int>() != plan->actor.traits.id) {
        return Error{where + ": the clip is not the one these options plan (" +
                     entry.at("label").get<std::string>() + " by performer " +
                     std::to_string(entry.at("performer").get<int>()) + ", planned " + plan->label +
                     " by performer " + std::to_string(plan->actor.traits.id) +
                     "): give the --seed, --split, --clips and distances it was written with"};
      }
    } catch (const json::exception& e) {
      return Error{where + ": " + e.what()};
    }
    plans.push_back(std::move(plan).value());
  }
  if (static_cast<int>(plans.size()) != o.clips) {
    return Error{manifest_path.string() + ": " + std::to_string(plans.size()) + " clips, --clips " +
                 std::to_string(o.clips)};
  }
  return write_pose_tracks(o.out / "poses.f32", plans_pose_tracks(plans));
}

Status write_preview(const fs::path& png, const PreviewOptions& options) {
  std::optional<MocapLibrary> mocap;
  if (!options.mocap_dir.empty()) {
    auto library = MocapLibrary::load(options.mocap_dir);
    if (library) mocap = std::move(library).value();
  }
  const int cols = static_cast<int>(options.distances_m.size());
  const int cell_w = options.cell_width_px, cell_h = cell_w * 3 / 4;
  const int label_h = 18;
  cv::Mat sheet(kGestureCount * (cell_h + label_h), cols * cell_w, CV_8UC3, cv::Scalar(24, 24, 24));
  for (int row = 0; row < kGestureCount; ++row) {
    for (int col = 0; col < cols; ++col) {
      ClipRequest r;
      r.seed = options.seed;
      r.index = row * cols + col;
      r.split = Split::kTrain;
      r.gesture = static_cast<Gesture>(row);
      r.distance_m = options.distances_m[col];
      r.environment = static_cast<Environment>((row + col) % kEnvironmentCount);
      r.clutter = Level::kNone;
      r.degradation = Level::kNone;
      r.sensor = Level::kNone;
      r.null_activity = NullActivity::kScratchingHead;
      auto plan = plan_clip(r, mocap ? &*mocap : nullptr);
      if (!plan) return plan.error();
      const Segment& s = plan->segments.front();
      const int frame_index = (s.start_frame + s.end_frame) / 2;
      const RenderedFrame frame = render_clip_frame(*plan, frame_index);
      const cv::Rect cell(col * cell_w, row * (cell_h + label_h) + label_h, cell_w, cell_h);
      cv::Mat scaled;
      cv::resize(frame.image, scaled, cell.size(), 0, 0, cv::INTER_AREA);
      scaled.copyTo(sheet(cell));
      const PersonBox& box = frame.boxes.front();
      if (box.visible && box.width >= 1 && box.height >= 1) {
        // The person at native pixels, enlarged with nearest neighbour: what the sensor has.
        const double pad = 0.15 * box.height;
        cv::Rect crop(static_cast<int>(box.x - pad), static_cast<int>(box.y - pad),
                      static_cast<int>(box.width + 2 * pad),
                      static_cast<int>(box.height + 2 * pad));
        crop &= cv::Rect(0, 0, frame.image.cols, frame.image.rows);
        const int inset_h = cell_h / 2;
        const int inset_w =
            std::max(1, std::min(cell_w / 2, crop.width * inset_h / std::max(crop.height, 1)));
        cv::Mat inset;
        cv::resize(frame.image(crop), inset, cv::Size(inset_w, inset_h), 0, 0, cv::INTER_NEAREST);
        const cv::Rect at(cell.x + cell_w - inset_w - 2, cell.y + 2, inset_w, inset_h);
        inset.copyTo(sheet(at));
        cv::rectangle(sheet, at, cv::Scalar(255, 255, 255), 1);
      }
      char text[96];
      std::snprintf(text, sizeof(text), "%s  %.0f m  %s",
                    std::string(gesture_name(r.gesture.value())).c_str(), options.distances_m[col],
                    std::string(environment_name(plan->environment)).c_str());
      cv::putText(sheet, text, {cell.x + 4, cell.y - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                  cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
    }
  }
  std::error_code ec;
  if (png.has_parent_path()) fs::create_directories(png.parent_path(), ec);
  if (!cv::imwrite(png.string(), sheet))
    return Error{"--preview " + png.string() + ": cannot write the PNG"};
  return Status::success();
}

}  // namespace digfleet::synth
