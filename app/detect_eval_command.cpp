// digfleet detect-eval: person detection against a dataset's ground-truth boxes (DESIGN.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <tuple>

#include "commands.hpp"
#include "detector_choice.hpp"
#include "digfleet/perception/clip_tensor.hpp"
#include "digfleet/perception/frame_lookahead.hpp"
#include "digfleet/perception/person_detector.hpp"
#include "digfleet/perception/person_search.hpp"
#include "digfleet/perception/tracker.hpp"
#include "digfleet/perception/video_source.hpp"

namespace digfleet::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct DetectEvalArguments {
  std::string data;
  std::string json_out;
  std::string misses_out;  // one JSON line per missed person box
  std::string boxes_out;   // one JSON line per evaluated person box, found or not
  DetectorChoice detector;
  int stride = 6;
  int max_clips = 0;
  bool track = false;   // score the followed box (PersonSearch), not every detection
  bool steady = false;  // --track: score the clip's followed boxes made steady, as cropped
  perception::PersonSearchConfig search;  // for --track
};

// One evaluated frame with a person in view: what was found there.
struct EvaluatedFrame {
  int index;  // in the clip
  cv::Rect2d truth;
  bool clipped;  // the person's box is cut by the frame's edge
  std::vector<perception::Detection> detections;
};

// --steady: the followed boxes of a clip replaced by the steady boxes the front end crops (a line
// through the centres over the frame index, the median size).
void make_steady(std::vector<EvaluatedFrame>& frames) {
  if (frames.empty()) return;
  std::vector<std::optional<cv::Rect2d>> boxes(static_cast<std::size_t>(frames.back().index) + 1);
  for (const EvaluatedFrame& f : frames) {
    if (!f.detections.empty()) boxes[static_cast<std::size_t>(f.index)] = f.detections.front().box;
  }
  boxes = perception::steady_boxes(boxes);
  for (EvaluatedFrame& f : frames) {
    if (!f.detections.empty()) f.detections.front().box = *boxes[static_cast<std::size_t>(f.index)];
  }
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// A manifest's [x, y, w, h] box.
cv::Rect2d truth_box(const json& box) {
  return {box[0].get<double>(), box[1].get<double>(), box[2].get<double>(), box[3].get<double>()};
}

// Whether the manifest marks the person's box in frame `i` as cut by the frame's edge.
bool clipped_at(const json& entry, int i) {
  return entry.contains("box_clipped") && entry["box_clipped"][i].get<bool>();
}

struct Band {
  double min, max;
  long boxes = 0, hits = 0;
  long top1_hits = 0;  // the detector's best detection is the person
};

int run_detect_eval(const DetectEvalArguments& a) {
  if (a.steady && !a.track) {
    std::cerr << "digfleet detect-eval: --steady makes the followed boxes steady; give --track\n";
    return 1;
  }
  auto detector = make_detector(a.detector, "--detector");
  if (!detector) {
    std::cerr << "digfleet detect-eval: " << detector.error().message << '\n';
    return 1;
  }
  const fs::path manifest_path = fs::path(a.data) / "manifest.jsonl";
  std::ifstream manifest(manifest_path);
  if (!manifest) {
    std::cerr << "digfleet detect-eval: --data " << a.data << ": no manifest.jsonl\n";
    return 1;
  }
  std::ofstream misses, every_box;
  for (auto [stream, path, flag] : {std::tuple{&misses, &a.misses_out, "--misses"},
                                    std::tuple{&every_box, &a.boxes_out, "--boxes"}}) {
    if (path->empty()) continue;
    stream->open(*path);
    if (!*stream) {
      std::cerr << "digfleet detect-eval: " << flag << " " << *path << ": cannot write\n";
      return 1;
    }
  }
  std::vector<Band> bands = {{2, 15}, {15, 30}, {30, 50}};
  std::vector<double> distance_errors;
  long frames = 0, false_positives = 0;
  int clips = 0;
  double detect_ms = 0;      // over every frame searched
  long searched_frames = 0;  // with a person in view or (tracked) without
  std::string line;
  int line_number = 0;
  while (std::getline(manifest, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (a.max_clips > 0 && clips >= a.max_clips) break;
    json entry;
    try {
      entry = json::parse(line);
    } catch (const json::exception& e) {
      std::cerr << "digfleet detect-eval: " << manifest_path.string() << ":" << line_number << ": "
                << e.what() << '\n';
      return 1;
    }
    if (!entry.contains("video") || !entry.contains("boxes") || !entry.contains("distance_m")) {
      std::cerr << "digfleet detect-eval: " << manifest_path.string() << ":" << line_number
                << ": needs the keys video, boxes and distance_m\n";
      return 1;
    }
    auto source = perception::open_video_file(fs::path(a.data) / entry["video"].get<std::string>());
    if (!source) {
      std::cerr << "digfleet detect-eval: " << source.error().message << '\n';
      return 1;
    }
    const double distance = entry["distance_m"].get<double>();
    const auto& boxes = entry["boxes"];
    perception::DepthConfig depth;
    depth.focal_px = 0.5 * (*source)->size().width /
                     std::tan(0.5 * entry.value("camera", json::object()).value("hfov_deg", 60.0) *
                              3.141592653589793 / 180.0);
    // Tracked: the person followed through the clip's evaluated frames in order, as the front
    // end follows a window's representative frames (follow_person).
    const bool motion = a.track && perception::uses_motion(a.search.acquisition);
    // The motion cue compares a frame with the one the flow pairs it with, a few frames on.
    const int gap = perception::ClipTensorConfig{}.flow_gap_frames;
    perception::FrameLookahead clip(**source, gap);
    std::vector<EvaluatedFrame> evaluated;  // the clip's frames with a person, scored below
    std::vector<cv::Mat> followed_frames, references;
    std::vector<int> followed_index;  // into the clip
    for (int i = 0;; ++i) {
      auto image = clip.at(i);
      if (!image) {
        std::cerr << "digfleet detect-eval: " << image.error().message << '\n';
        return 1;
      }
      if (*image == nullptr) break;
      const cv::Mat& frame = **image;
      const bool has_truth = i < static_cast<int>(boxes.size()) && !boxes[i].is_null();
      // The tracked search also follows the person through frames where nobody is in view.
      if (i % a.stride != 0 || (!has_truth && !a.track)) continue;
      if (a.track) {
        followed_frames.push_back(frame.clone());
        followed_index.push_back(i);
        cv::Mat reference;
        if (motion) {
          auto found = clip.reference(i);
          if (!found) {
            std::cerr << "digfleet detect-eval: " << found.error().message << '\n';
            return 1;
          }
          reference = found->clone();
        }
        references.push_back(reference);
        continue;
      }
      const auto started = std::chrono::steady_clock::now();
      auto detections = (*detector)->detect(frame);
      detect_ms += ms_since(started);
      if (!detections) {
        std::cerr << "digfleet detect-eval: " << detections.error().message << '\n';
        return 1;
      }
      ++searched_frames;
      evaluated.push_back({i, truth_box(boxes[i]), clipped_at(entry, i), std::move(*detections)});
    }
    if (a.track) {
      const auto started = std::chrono::steady_clock::now();
      auto followed = perception::follow_person(**detector, a.search, followed_frames, references);
      detect_ms += ms_since(started);
      if (!followed) {
        std::cerr << "digfleet detect-eval: " << followed.error().message << '\n';
        return 1;
      }
      searched_frames += static_cast<long>(followed_frames.size());
      for (std::size_t k = 0; k < followed_index.size(); ++k) {
        const int i = followed_index[k];
        if (i >= static_cast<int>(boxes.size()) || boxes[i].is_null()) continue;
        std::vector<perception::Detection> found;
        if (followed->boxes[k]) found.push_back({*followed->boxes[k], 1.0});
        evaluated.push_back({i, truth_box(boxes[i]), clipped_at(entry, i), std::move(found)});
      }
    }
    if (a.steady) make_steady(evaluated);
    for (const EvaluatedFrame& f : evaluated) {
      ++frames;
      // The detection that overlaps the person most (the first, when none does).
      const perception::Detection* best = f.detections.empty() ? nullptr : &f.detections.front();
      double best_iou = 0;
      for (const auto& d : f.detections) {
        const double overlap = perception::iou(d.box, f.truth);
        if (overlap > best_iou) best_iou = overlap, best = &d;
      }
      if ((misses && best_iou < 0.5) || every_box) {
        json miss = {{"video", entry["video"]},
                     {"frame", f.index},
                     {"distance_m", distance},
                     {"truth", {f.truth.x, f.truth.y, f.truth.width, f.truth.height}},
                     {"best_iou", best_iou},
                     {"detections", f.detections.size()}};
        if (best != nullptr)
          miss["best"] = {best->box.x, best->box.y, best->box.width, best->box.height};
        if (misses && best_iou < 0.5) misses << miss.dump() << '\n';
        if (every_box) {
          // Every detection with its score, for reading how the search ranked the person.
          json all = json::array();
          for (const auto& d : f.detections)
            all.push_back({d.box.x, d.box.y, d.box.width, d.box.height, d.score});
          miss["all"] = std::move(all);
          every_box << miss.dump() << '\n';
        }
      }
      const bool top1 =
          !f.detections.empty() && perception::iou(f.detections.front().box, f.truth) >= 0.5;
      for (const auto& d : f.detections)
        false_positives += perception::iou(d.box, f.truth) < 0.5 ? 1 : 0;
      for (Band& band : bands) {
        if (distance >= band.min && (distance < band.max || (band.max == 50 && distance <= 50))) {
          ++band.boxes;
          if (best_iou >= 0.5) ++band.hits;
          if (top1) ++band.top1_hits;
        }
      }
      if (best != nullptr && best_iou >= 0.5 && !f.clipped) {
        distance_errors.push_back(
            std::abs(perception::estimate_distance_m(best->box, depth) - distance) / distance);
      }
    }
    ++clips;
  }
  json recall = json::array();
  for (const Band& band : bands) {
    recall.push_back(
        {{"min", band.min},
         {"max", band.max},
         {"boxes", band.boxes},
         {"recall",
          band.boxes > 0 ? json(static_cast<double>(band.hits) / band.boxes) : json(nullptr)},
         {"recall_top1", band.boxes > 0 ? json(static_cast<double>(band.top1_hits) / band.boxes)
                                        : json(nullptr)}});
  }
  double median = 0;
  if (!distance_errors.empty()) {
    std::nth_element(distance_errors.begin(),
                     distance_errors.begin() + static_cast<long>(distance_errors.size() / 2),
                     distance_errors.end());
    median = distance_errors[distance_errors.size() / 2];
  }
  const json result = {
      {"detector", (*detector)->name()},
      {"detector_setup", detector_setup(a.detector)},
      {"mode", a.track ? std::string(a.search.reacquire ? "tracked, re-acquiring" : "tracked") +
                             (a.steady ? ", steady" : "")
                       : std::string("every detection")},
      {"candidate_tracks", a.track ? a.search.acquisition.candidate_tracks : 0},
      {"clips", clips},
      {"frames", frames},
      {"recall_by_distance", recall},
      {"distance_error_median", distance_errors.empty() ? json(nullptr) : json(median)},
      {"false_positives_per_frame",
       frames > 0 ? static_cast<double>(false_positives) / frames : 0.0},
      {"ms_per_frame", searched_frames > 0 ? detect_ms / searched_frames : 0.0}};
  std::cout << result.dump(2) << '\n';
  if (!a.json_out.empty()) {
    std::ofstream out(a.json_out);
    out << result.dump(2) << '\n';
    if (!out) {
      std::cerr << "digfleet detect-eval: --json " << a.json_out << ": cannot write\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

Action add_detect_eval_command(CLI::App& app) {
  auto args = std::make_shared<DetectEvalArguments>();
  CLI::App* cmd = app.add_subcommand(
      "detect-eval", "Evaluate person detection against a dataset's ground-truth boxes");
  cmd->add_option("--data", args->data, "Dataset folder with manifest.jsonl")->required();
  cmd->add_option("--json", args->json_out, "Write the result JSON here");
  cmd->add_option(
      "--misses", args->misses_out,
      "Write every missed person box here (JSON lines: video, frame, truth, best match)");
  cmd->add_option("--boxes", args->boxes_out,
                  "Write every evaluated person box here, found or not (the lines of --misses, and "
                  "every detection as x, y, w, h, score)");
  add_detector_options(cmd, args->detector, "--detector",
                       "Person detector: cnn, range, hog or dnn");
  cmd->add_option("--stride", args->stride, "Evaluate every k-th frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-clips", args->max_clips, "Stop after this many clips (0: all)");
  cmd->add_flag("--track", args->track,
                "Score the one box the front end's search and tracker follow through each clip's "
                "evaluated frames, not every detection");
  cmd->add_flag("--steady", args->steady,
                "--track: score each clip's followed boxes made steady as the front end crops them "
                "(a line through the centres over the frame index, the median size)");
  cmd->add_option("--motion-weight", args->search.acquisition.motion_weight,
                  "--track: weight of motion against the detector's score when a whole-frame "
                  "search picks the person (0: the score alone)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--motion-full", args->search.acquisition.full_motion_grey,
                  "--track: mean grey-level change (0..255) that counts as full motion")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 255.0));
  cmd->add_option("--track-smoothing", args->search.tracker.smoothing,
                  "--track: weight of a frame's detection in the tracked box (1: the detection "
                  "alone; less blends in the box predicted from the earlier frames)")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 1.0));
  cmd->add_option("--candidate-tracks", args->search.acquisition.candidate_tracks,
                  "--track: detections of the first whole-frame search each followed through the "
                  "clip before the track with the best score is kept (1: the best detection)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--track-motion-weight", args->search.acquisition.track_motion_weight,
                  "--track: weight of a candidate track's mean box motion in its score "
                  "(min(1, motion / --motion-full))")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--track-drift-weight", args->search.acquisition.track_drift_weight,
                  "--track: penalty per box height a candidate track's centre moved")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_flag("--reacquire", args->search.reacquire,
                "--track: a whole-frame search after region misses restarts the track on its best "
                "detection when none associates with the track");
  return [args] { return run_detect_eval(*args); };
}

}  // namespace digfleet::app
