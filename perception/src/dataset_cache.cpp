#include "digfleet/perception/dataset_cache.hpp"

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "digfleet/core/fnv1a.hpp"
#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/perception/video_source.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kMagic[4] = {'D', 'G', 'F', 'C'};
constexpr std::uint32_t kVersion = 1;  // a tensor; caches without poses keep this version
// A tensor and the keypoints in its crops: version 1's header, a uint32 keypoint count, the
// tensor, then float32 keypoints [frame][keypoint][x, y].
constexpr std::uint32_t kVersionWithKeypoints = 2;

struct Header {
  char magic[4];
  std::uint32_t version, frames, channels, size;
  std::int32_t label_id;
  float distance_m, distance_estimate_m, mean_flow_px;
};

std::size_t payload_bytes(const Header& h) {
  return static_cast<std::size_t>(h.frames) * h.channels * h.size * h.size * sizeof(std::uint16_t);
}

std::size_t keypoint_bytes(const Header& h, std::uint32_t keypoints) {
  return static_cast<std::size_t>(h.frames) * keypoints * 2 * sizeof(float);
}

// `keypoints`: [frame][keypoint][x, y] for `keypoint_count` keypoints, or empty.
Status write_clip(const fs::path& file, const ClipTensor& t, int label_id, double distance_m,
                  std::uint32_t keypoint_count = 0, const std::vector<float>& keypoints = {}) {
  Header h{};
  std::memcpy(h.magic, kMagic, 4);
  h.version = keypoint_count > 0 ? kVersionWithKeypoints : kVersion;
  h.frames = static_cast<std::uint32_t>(t.frames);
  h.channels = ClipTensor::kChannels;
  h.size = static_cast<std::uint32_t>(t.size);
  h.label_id = label_id;
  h.distance_m = static_cast<float>(distance_m);
  h.distance_estimate_m = static_cast<float>(t.distance_m);
  h.mean_flow_px = static_cast<float>(t.mean_flow_px);
  cv::Mat values(1, static_cast<int>(t.data.size()), CV_32F, const_cast<float*>(t.data.data()));
  cv::Mat half;
  values.convertTo(half, CV_16F);
  const fs::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(&h), sizeof(h));
    if (keypoint_count > 0) {
      out.write(reinterpret_cast<const char*>(&keypoint_count), sizeof(keypoint_count));
    }
    out.write(reinterpret_cast<const char*>(half.data),
              static_cast<std::streamsize>(payload_bytes(h)));
    out.write(reinterpret_cast<const char*>(keypoints.data()),
              static_cast<std::streamsize>(keypoints.size() * sizeof(float)));
    if (!out) return Error{partial.string() + ": write failed"};
  }
  std::error_code ec;
  fs::rename(partial, file, ec);  // complete files only: an interrupted write leaves a .partial
  if (ec) return Error{file.string() + ": " + ec.message()};
  return Status::success();
}

// A whole cached clip of the kind this cache makes (with keypoints or without).
bool complete(const fs::path& file, bool with_keypoints) {
  std::ifstream in(file, std::ios::binary);
  Header h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof(h))) return false;
  std::uint32_t keypoints = 0;
  if (with_keypoints && !in.read(reinterpret_cast<char*>(&keypoints), sizeof(keypoints))) {
    return false;
  }
  std::error_code ec;
  const std::size_t expected = with_keypoints ? sizeof(Header) + sizeof(keypoints) +
                                                    payload_bytes(h) + keypoint_bytes(h, keypoints)
                                              : sizeof(Header) + payload_bytes(h);
  return std::memcmp(h.magic, kMagic, 4) == 0 &&
         h.version == (with_keypoints ? kVersionWithKeypoints : kVersion) &&
         fs::file_size(file, ec) == expected;
}

}  // namespace

Result<std::vector<CacheIndexEntry>> read_cache_index(const fs::path& cache) {
  const fs::path file = cache / "index.jsonl";
  std::ifstream index(file);
  if (!index) return Error{file.string() + ": missing (make the cache with digfleet preprocess)"};
  std::vector<CacheIndexEntry> entries;
  int number = 0;
  for (std::string line; std::getline(index, line);) {
    ++number;
    if (line.empty()) continue;
    try {
      const json entry = json::parse(line);
      if (entry.value("nobody", false)) continue;  // nobody in view: no tensor
      entries.push_back({cache / entry.at("file").get<std::string>(), entry.value("label_id", -1)});
    } catch (const json::exception& e) {
      return Error{file.string() + ":" + std::to_string(number) + ": " + e.what()};
    }
  }
  return entries;
}

Result<CachedClip> read_cached_clip(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot open cached clip"};
  Header h{};
  if (!in.read(reinterpret_cast<char*>(&h), sizeof(h)) || std::memcmp(h.magic, kMagic, 4) != 0) {
    return Error{file.string() + ": not a DiG-Fleet cached clip"};
  }
  if (h.version != kVersion && h.version != kVersionWithKeypoints)
    return Error{file.string() + ": cache version " + std::to_string(h.version) + " is not " +
                 std::to_string(kVersion) + " or " + std::to_string(kVersionWithKeypoints)};
  std::uint32_t keypoint_count = 0;
  if (h.version == kVersionWithKeypoints &&
      (!in.read(reinterpret_cast<char*>(&keypoint_count), sizeof(keypoint_count)) ||
       keypoint_count == 0 || keypoint_count > 1000)) {
    return Error{file.string() + ": implausible keypoint count in the header"};
  }
  if (h.channels != ClipTensor::kChannels || h.frames == 0 || h.size == 0 || h.frames > 1024 ||
      h.size > 1024) {
    return Error{file.string() + ": implausible tensor shape in the header"};
  }
  cv::Mat half(1, static_cast<int>(payload_bytes(h) / 2), CV_16F);
  if (!in.read(reinterpret_cast<char*>(half.data),
               static_cast<std::streamsize>(payload_bytes(h)))) {
    return Error{file.string() + ": truncated cached clip"};
  }
  CachedClip clip;
  if (keypoint_count > 0) {
    clip.keypoint_count = static_cast<int>(keypoint_count);
    clip.keypoints.resize(keypoint_bytes(h, keypoint_count) / sizeof(float));
    if (!in.read(reinterpret_cast<char*>(clip.keypoints.data()),
                 static_cast<std::streamsize>(keypoint_bytes(h, keypoint_count)))) {
      return Error{file.string() + ": truncated cached clip"};
    }
  }
  cv::Mat values;
  half.convertTo(values, CV_32F);
  clip.tensor.frames = static_cast<int>(h.frames);
  clip.tensor.size = static_cast<int>(h.size);
  clip.tensor.data.assign(values.begin<float>(), values.end<float>());
  clip.tensor.distance_m = h.distance_estimate_m;
  clip.tensor.mean_flow_px = h.mean_flow_px;
  clip.label_id = h.label_id;
  clip.distance_m = h.distance_m;
  return clip;
}

std::vector<float> keypoints_in_crop(const float* xy, int count, const cv::Rect2d& square) {
  std::vector<float> out(static_cast<std::size_t>(count) * 2);
  for (int k = 0; k < count; ++k) {
    out[2 * k] = static_cast<float>(2 * (xy[2 * k] - square.x) / square.width - 1);
    out[2 * k + 1] = static_cast<float>(2 * (xy[2 * k + 1] - square.y) / square.height - 1);
  }
  return out;
}

std::vector<std::optional<cv::Rect2d>> manifest_boxes(const json& entry, std::size_t frames) {
  std::vector<std::optional<cv::Rect2d>> boxes(frames);
  const json& b = entry.at("boxes");
  for (std::size_t k = 0; k < frames && k < b.size(); ++k) {
    if (!b[k].is_null()) {
      boxes[k] = cv::Rect2d(b[k][0].get<double>(), b[k][1].get<double>(), b[k][2].get<double>(),
                            b[k][3].get<double>());
    }
  }
  return boxes;
}

std::string cache_fingerprint(const std::string& manifest_text, const CacheOptions& options) {
  const std::uint64_t hash = fnv1a(manifest_text);
  const FrontEndConfig& f = options.front_end;
  json j = {{"version", kVersion},
            {"manifest_fnv1a", std::to_string(hash)},
            {"boxes", options.boxes == BoxSource::kTruth ? "truth" : "detector"},
            {"detector", options.boxes == BoxSource::kTruth ? "" : options.detector_name},
            {"frames", f.selection.frames},
            {"time_weight", f.selection.time_weight},
            {"selection_iterations", f.selection.max_iterations},
            {"selection_seed", f.selection.seed},
            {"size_px", f.tensor.crop.size_px},
            {"user_to_image_ratio", f.tensor.crop.user_to_image_ratio},
            {"focal_px", f.tensor.depth.focal_px},
            {"person_height_m", f.tensor.depth.person_height_m},
            {"depth_scale_m", f.tensor.depth_scale_m},
            {"flow_gap_frames", f.tensor.flow_gap_frames},
            {"flow_supersample", f.tensor.flow_supersample},
            {"steady_boxes", f.steady_boxes}};
  // Only caches made with another flow than DIS's medium preset carry this key.
  if (f.tensor.flow_preset != FlowPreset::kMedium)
    j["flow_preset"] = flow_preset_name(f.tensor.flow_preset);
  // Nor this, but those with the camera's motion taken out of the crops.
  if (f.camera_motion.compensate) j["compensate_camera_motion"] = true;
  if (options.boxes == BoxSource::kDetector) {
    // The detector's boxes depend on when the whole frame is searched.
    const PersonSearchConfig& search = f.search;
    j["region_misses_before_whole_frame"] = search.region_misses_before_whole_frame;
    // Only caches made with the motion cue or with re-acquisition carry these keys.
    if (search.acquisition.motion_weight != 0) {
      j["acquisition_motion_weight"] = search.acquisition.motion_weight;
      j["acquisition_full_motion_grey"] = search.acquisition.full_motion_grey;
    }
    if (search.reacquire) j["reacquire"] = true;
    // Only caches made with candidate tracks carry these keys.
    if (search.acquisition.candidate_tracks != 1) {
      j["candidate_tracks"] = search.acquisition.candidate_tracks;
      j["track_motion_weight"] = search.acquisition.track_motion_weight;
      j["track_drift_weight"] = search.acquisition.track_drift_weight;
    }
    // Only caches that name the detector's model and settings carry this key.
    if (!options.detector_setup.empty()) j["detector_setup"] = options.detector_setup;
  }
  // Only caches with the poses in their crops carry this key.
  if (options.poses) j["poses"] = true;
  if (options.window_start != 0 || options.window_frames != 0) {
    // Only sub-window caches carry these keys: whole-clip caches keep their earlier record.
    j["window_start"] = options.window_start;
    j["window_frames"] = options.window_frames;
  }
  return j.dump();
}

Result<CacheSummary> build_cache(const CacheOptions& options, const CacheProgress& progress) {
  const fs::path manifest_path = options.data / "manifest.jsonl";
  std::ifstream manifest(manifest_path);
  if (!manifest) return Error{"--data " + options.data.string() + ": no manifest.jsonl"};
  std::string manifest_text{std::istreambuf_iterator<char>(manifest),
                            std::istreambuf_iterator<char>()};
  manifest.clear();
  manifest.seekg(0);
  if (options.boxes == BoxSource::kDetector && !options.detector && !options.detector_factory)
    return Error{"preprocess: detector boxes need a detector"};
  std::vector<json> entries;
  std::string line;
  int number = 0;
  std::size_t consumed = 0;  // bytes of the manifest read so far
  while (std::getline(manifest, line)) {
    ++number;
    consumed += line.size() + 1;
    if (line.empty()) continue;
    if (options.max_clips > 0 && static_cast<int>(entries.size()) == options.max_clips) {
      // The first clips only: the cache is that of a manifest of those lines.
      manifest_text.resize(consumed - line.size() - 1);
      break;
    }
    try {
      entries.push_back(json::parse(line));
    } catch (const json::exception& e) {
      return Error{manifest_path.string() + ":" + std::to_string(number) + ": " + e.what()};
    }
    const json& e = entries.back();
    if (!e.contains("video") || !e.contains("label_id") || !e.contains("distance_m") ||
        !e.contains("boxes")) {
      return Error{manifest_path.string() + ":" + std::to_string(number) +
                   ": needs video, label_id, distance_m and boxes"};
    }
  }
  std::optional<PoseTracks> poses;
  if (options.poses) {
    auto tracks = read_pose_tracks(options.data / "poses.f32");
    if (!tracks) {
      return Error{"--poses: " + tracks.error().message +
                   " (digfleet synth --poses-only writes it for a dataset made before it did)"};
    }
    const int clips =
        options.max_clips > 0 ? std::min(tracks->clips, options.max_clips) : tracks->clips;
    if (clips != static_cast<int>(entries.size())) {
      return Error{"--poses: " + (options.data / "poses.f32").string() + ": " +
                   std::to_string(tracks->clips) + " clips, the manifest " +
                   std::to_string(entries.size())};
    }
    poses = std::move(tracks).value();
  }
  const fs::path out = options.out.empty() ? options.data / "cache" : options.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error{out.string() + ": cannot create the cache folder: " + ec.message()};

  const auto started = std::chrono::steady_clock::now();
  CacheSummary summary;
  // Tensors made from another manifest or another front end are derived data of something
  // else: drop them (and the index) before anything is reused.
  const std::string fingerprint = cache_fingerprint(manifest_text, options);
  {
    std::ifstream recorded_file(out / "cache.json");
    const std::string recorded{std::istreambuf_iterator<char>(recorded_file),
                               std::istreambuf_iterator<char>()};
    if (recorded != fingerprint) {
      for (const auto& entry : fs::directory_iterator(out, ec)) {
        const auto ext = entry.path().extension();
        if (ext == ".dgc" || ext == ".nobody" || ext == ".partial" ||
            entry.path().filename() == "index.jsonl") {
          if (ext == ".dgc") ++summary.discarded;
          fs::remove(entry.path(), ec);
        }
      }
      ec.clear();
      std::ofstream record(out / "cache.json", std::ios::trunc);
      record << fingerprint;
      if (!record) return Error{(out / "cache.json").string() + ": cannot write"};
    }
  }
  summary.clips = static_cast<int>(entries.size());
  std::atomic<int> next{0}, done{0}, written{0}, reused{0};
  std::mutex mutex;
  std::optional<Error> failure;
  auto worker = [&] {
    AppearanceMotionEmbedder embedder;
    std::shared_ptr<PersonDetector> own_detector;
    if (options.boxes == BoxSource::kDetector && options.detector_factory) {
      auto made = options.detector_factory();
      if (!made) {
        std::lock_guard lock(mutex);
        if (!failure) failure = made.error();
        return;
      }
      own_detector = std::move(made).value();
    }
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= static_cast<int>(entries.size())) return;
      {
        std::lock_guard lock(mutex);
        if (failure) return;
      }
      const json& e = entries[static_cast<std::size_t>(i)];
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.dgc", i);
      const fs::path file = out / name;
      auto fail = [&](const std::string& message) {
        std::lock_guard lock(mutex);
        if (!failure) failure = Error{message};
      };
      fs::path nobody_marker = file;
      nobody_marker.replace_extension(".nobody");
      if (complete(file, poses.has_value()) || fs::exists(nobody_marker)) {
        ++reused;
      } else {
        auto source = open_video_file(options.data / e["video"].get<std::string>());
        if (!source) return fail(source.error().message);
        auto frames = read_all(**source);
        if (!frames) return fail(frames.error().message);
        const std::size_t first = static_cast<std::size_t>(options.window_start);
        const std::size_t length = options.window_frames > 0
                                       ? static_cast<std::size_t>(options.window_frames)
                                       : frames->size() - std::min(first, frames->size());
        if (first + length > frames->size() || length == 0) {
          return fail(e["video"].get<std::string>() + ": " + std::to_string(frames->size()) +
                      " frames, the window needs frames " + std::to_string(first) + " to " +
                      std::to_string(first + length));
        }
        std::vector<cv::Mat> window;
        for (std::size_t k = first; k < first + length; ++k) {
          window.push_back(std::move((*frames)[k].image));
        }
        Result<ClipTensor> tensor = Error{"unset"};
        if (options.boxes == BoxSource::kTruth) {
          auto boxes = manifest_boxes(e, first + length);
          boxes.erase(boxes.begin(), boxes.begin() + static_cast<std::ptrdiff_t>(first));
          tensor = known_boxes_to_tensor(window, boxes, embedder, options.front_end);
        } else if (own_detector) {
          tensor = window_to_tensor(window, *own_detector, embedder, options.front_end);
        } else {
          std::lock_guard lock(mutex);  // one shared detector, used in turn
          tensor = window_to_tensor(window, *options.detector, embedder, options.front_end);
        }
        if (!tensor && tensor.error().message == kNobodyInWindow) {
          // Nobody in view (a walker who never enters the frame): recorded, not an error. The
          // run-time recognizer answers null for such a window; training skips it.
          std::ofstream marker(nobody_marker);
          if (!marker) return fail(nobody_marker.string() + ": cannot write");
          ++written;
          const int finished = done.fetch_add(1) + 1;
          if (progress) {
            std::lock_guard lock(mutex);
            progress(finished, summary.clips);
          }
          continue;
        }
        if (!tensor) return fail(e["video"].get<std::string>() + ": " + tensor.error().message);
        std::vector<float> keypoints;
        if (poses) {
          for (int t = 0; t < tensor->frames; ++t) {
            const int f = options.window_start + tensor->window_frames[static_cast<std::size_t>(t)];
            if (f >= poses->frames) {
              return fail((options.data / "poses.f32").string() + ": clip " + std::to_string(i) +
                          " has no pose for frame " + std::to_string(f));
            }
            const auto crop =
                keypoints_in_crop(&poses->xy[poses->offset(i, f, 0)], poses->keypoints,
                                  tensor->squares[static_cast<std::size_t>(t)]);
            keypoints.insert(keypoints.end(), crop.begin(), crop.end());
          }
        }
        if (Status s =
                write_clip(file, *tensor, e["label_id"].get<int>(), e["distance_m"].get<double>(),
                           poses ? static_cast<std::uint32_t>(poses->keypoints) : 0, keypoints);
            !s) {
          return fail(s.error().message);
        }
        ++written;
      }
      const int finished = done.fetch_add(1) + 1;
      if (progress) {
        std::lock_guard lock(mutex);
        progress(finished, summary.clips);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, std::min(options.threads, summary.clips)); ++t)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) return *failure;
  // The index: one line per clip with its cache file and the manifest's labels and conditions.
  std::ofstream index(out / "index.jsonl.partial", std::ios::trunc);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.dgc", static_cast<int>(i));
    fs::path nobody_marker = out / name;
    nobody_marker.replace_extension(".nobody");
    const bool nobody = fs::exists(nobody_marker, ec);
    json row = {{"file", nobody ? json(nullptr) : json(name)}};
    if (nobody) row["nobody"] = true;
    for (const char* key : {"video", "label", "label_id", "distance_m", "environment", "lighting",
                            "clutter", "degradation", "sensor"}) {
      if (entries[i].contains(key)) row[key] = entries[i][key];
    }
    index << row.dump() << '\n';
    if (!nobody) summary.bytes += static_cast<long long>(fs::file_size(out / name, ec));
    summary.nobody += nobody ? 1 : 0;
  }
  index.close();
  fs::rename(out / "index.jsonl.partial", out / "index.jsonl", ec);
  if (ec) return Error{(out / "index.jsonl").string() + ": " + ec.message()};
  summary.written = written;
  summary.reused = reused;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace digfleet::perception
