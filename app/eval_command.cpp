// digfleet eval: a DiG-Net model on a generated dataset through the whole pipeline from the video
// files (frame selection, person detection and tracking, crop, flow, depth, model), with the
// paper's metrics. A clip's prediction is the mean over views: the whole clip and sub-windows of it
// (multi_view.hpp).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <utility>

#include "commands.hpp"
#include "detector_choice.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/front_end.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/metrics.hpp"
#include "digfleet/perception/multi_view.hpp"
#include "digfleet/perception/stream_recognizer.hpp"
#include "digfleet/perception/video_source.hpp"
#include "digfleet/synth/gesture.hpp"
#include "flow_option.hpp"
#include "json_lines.hpp"
#include "progress.hpp"

namespace digfleet::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct EvalArguments {
  std::string model = DIGFLEET_DEFAULT_MODEL;
  // Models whose class probabilities are averaged with --model's, window by window, each through
  // a front end of its own (its frames, its selection).
  std::vector<std::string> and_models;
  std::string data, json_out, plots, card;
  std::string predictions;  // JSON lines: each clip's probabilities, for calibration and analysis
  DetectorChoice detector;
  int threads = 2;
  perception::ViewConfig views;  // the clip's prediction: the mean over the whole and sub-windows
  perception::InferenceOptions inference;  // mirror: each window and its mirror image
  int gss_window = 63;                     // frames per sliding window for GSS
  int gss_stride = 7;                      // frames between GSS windows
  int max_clips = 0;
  bool truth_boxes = false;      // the manifest's boxes instead of the detector (an oracle)
  bool per_frame_boxes = false;  // crops at each frame's tracked box, not steadied over the window
  int candidate_tracks = perception::AcquisitionConfig{}.candidate_tracks;
  std::optional<perception::FlowPreset> flow_preset;  // nothing: the model's
  // Shaking windows compensated, whatever the model learnt (RecognizerConfig's default).
  bool compensate_camera_motion = perception::RecognizerConfig{}.compensate_camera_motion;
  // The windows after the whole clip (its views, and the GSS windows) start at the person its
  // window tracked and reuse the frames searched before them, as a stream's windows follow each
  // other (off: each window searches afresh).
  bool views_follow_whole = false;
  bool quiet = false;
};

struct ClipResult {
  int truth = -1;
  int predicted = -1;
  perception::ClassProbabilities probabilities{};  // the mean over the views
  double distance_m = 0;
  double estimated_distance_m = 0;
  std::vector<perception::ClassProbabilities> window_probabilities;  // GSS windows
  double latency_ms = 0;  // every view of the clip: front end + model
  bool person_found = false;
};

struct Prepared {
  perception::Prediction prediction;
  double distance_m = 0;
  bool found = false;
};

// The model's answer for a window's tensor; no tensor (nobody found) is a confident null.
Result<Prepared> classify_tensor(const Result<perception::ClipTensor>& tensor,
                                 const perception::GestureModel& model,
                                 const perception::InferenceOptions& inference) {
  Prepared out;
  if (!tensor) {
    out.prediction.label = perception::kClassCount - 1;
    out.prediction.confidence = 1.0;
    out.prediction.probabilities[perception::kClassCount - 1] = 1.0;
    return out;
  }
  auto prediction = model.predict(*tensor, inference);
  if (!prediction) return prediction.error();
  out.prediction = *prediction;
  out.distance_m = tensor->distance_m;
  out.found = true;
  return out;
}

Result<Prepared> classify_window(const std::vector<cv::Mat>& window,
                                 perception::PersonDetector& detector,
                                 const perception::FrameEmbedder& embedder,
                                 const perception::FrontEndConfig& front_end,
                                 const perception::GestureModel& model,
                                 const perception::InferenceOptions& inference,
                                 perception::WindowMemory& memory) {
  return classify_tensor(
      perception::window_to_tensor(window, detector, embedder, front_end, nullptr, &memory), model,
      inference);
}

// The same classification with the generator's boxes in place of detection and tracking: the
// upper bound that tells the detector's share of the errors from the model's.
Result<Prepared> classify_window_with_boxes(const std::vector<cv::Mat>& window,
                                            const std::vector<std::optional<cv::Rect2d>>& boxes,
                                            const perception::FrameEmbedder& embedder,
                                            const perception::FrontEndConfig& front_end,
                                            const perception::GestureModel& model,
                                            const perception::InferenceOptions& inference,
                                            const std::vector<cv::Point2d>& camera_offsets) {
  const auto tensor =
      perception::known_boxes_to_tensor(window, boxes, embedder, front_end, camera_offsets);
  if (!tensor && tensor.error().message != perception::kNobodyInWindow) return tensor.error();
  return classify_tensor(tensor, model, inference);
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double position = q * double(values.size() - 1);
  const auto low = static_cast<std::size_t>(position);
  const std::size_t high = std::min(values.size() - 1, low + 1);
  return values[low] + (values[high] - values[low]) * (position - double(low));
}

void draw_confusion(const perception::ConfusionMatrix& m, const fs::path& file) {
  const int cell = 40, margin = 110, n = static_cast<int>(m.size());
  cv::Mat image(margin + n * cell + 10, margin + n * cell + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < n; ++r) {
    int total = 0;
    for (int c = 0; c < n; ++c) total += m[r][c];
    for (int c = 0; c < n; ++c) {
      const double share = total > 0 ? double(m[r][c]) / total : 0.0;
      const cv::Rect box(margin + c * cell, margin + r * cell, cell, cell);
      cv::rectangle(image, box, cv::Scalar(255 - 200 * share, 255 - 120 * share, 255 - 40 * share),
                    cv::FILLED);
      cv::rectangle(image, box, cv::Scalar(200, 200, 200));
      if (m[r][c] > 0) {
        cv::putText(image, std::to_string(m[r][c]), {box.x + 6, box.y + 25},
                    cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    share > 0.5 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0));
      }
    }
    const std::string name(synth::gesture_name(static_cast<synth::Gesture>(r)));
    cv::putText(image, name, {4, margin + r * cell + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    cv::Mat label(cell, margin - 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, name, {4, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    rotated.copyTo(image(cv::Rect(margin + r * cell, 0, cell, margin - 4)));
  }
  cv::imwrite(file.string(), image);
}

void draw_accuracy_by_distance(const json& bands, const fs::path& file) {
  const int width = 640, height = 360, left = 60, bottom = 40, top = 20;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double max_distance = bands.empty() ? 30.0 : bands.back()["max"].get<double>();
  auto to_px = [&](double d, double acc) {
    return cv::Point(left + static_cast<int>(d / max_distance * (width - left - 20)),
                     height - bottom - static_cast<int>(acc * (height - bottom - top)));
  };
  cv::line(image, to_px(0, 0), to_px(max_distance, 0), {0, 0, 0});
  cv::line(image, to_px(0, 0), to_px(0, 1), {0, 0, 0});
  for (int a = 0; a <= 10; a += 2) {
    cv::putText(image, std::to_string(a * 10) + "%", to_px(0, a / 10.0) + cv::Point(-50, 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    cv::line(image, to_px(0, a / 10.0), to_px(max_distance, a / 10.0), {225, 225, 225});
  }
  std::vector<cv::Point> points;
  for (const json& b : bands) {
    if (b["clips"].get<int>() == 0) continue;
    const double mid = (b["min"].get<double>() + b["max"].get<double>()) / 2;
    points.push_back(to_px(mid, b["accuracy"].get<double>()));
    cv::putText(image, std::to_string(static_cast<int>(b["max"].get<double>())) + " m",
                to_px(b["max"].get<double>(), 0) + cv::Point(-14, 18), cv::FONT_HERSHEY_SIMPLEX,
                0.4, {0, 0, 0});
  }
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    cv::line(image, points[i], points[i + 1], {180, 90, 20}, 2, cv::LINE_AA);
  }
  for (const auto& p : points) cv::circle(image, p, 4, {180, 90, 20}, cv::FILLED, cv::LINE_AA);
  cv::putText(image, "accuracy against distance", {left, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 0, 0});
  cv::imwrite(file.string(), image);
}

// A model of the evaluation and the front end that feeds it.
struct EvaluatedModel {
  perception::GestureModel model;
  perception::FrontEndConfig front_end;
};

int run_eval(EvalArguments& a) {
  if (!a.card.empty() && !a.and_models.empty()) {
    std::cerr << "digfleet eval: --card with --and-model: a card is one model's; write the "
                 "averaged models' metrics with --json\n";
    return 2;
  }
  std::vector<EvaluatedModel> models;
  std::vector<std::pair<std::string, const char*>> files = {{a.model, "--model"}};
  for (const std::string& file : a.and_models) files.emplace_back(file, "--and-model");
  for (const auto& [file, flag] : files) {
    auto loaded = perception::GestureModel::load(file);
    if (!loaded) {
      std::cerr << "digfleet eval: " << flag << ' ' << loaded.error().message << '\n';
      return 1;
    }
    perception::FrontEndConfig front_end = perception::front_end_for(loaded->config());
    front_end.steady_boxes = !a.per_frame_boxes;
    front_end.search.acquisition.candidate_tracks = a.candidate_tracks;
    if (a.flow_preset) front_end.tensor.flow_preset = *a.flow_preset;
    front_end.camera_motion.compensate = a.compensate_camera_motion;
    models.push_back({std::move(*loaded), front_end});
  }
  // The camera's motion is measured with the first model's settings (every model's are the
  // same: they come from the flags).
  const perception::FrontEndConfig& front_end = models.front().front_end;
  const fs::path manifest_path = fs::path(a.data) / "manifest.jsonl";
  if (!fs::exists(manifest_path)) {
    std::cerr << "digfleet eval: --data " << a.data << ": no manifest.jsonl\n";
    return 1;
  }
  std::vector<json> entries;
  const Status read = read_json_lines(manifest_path, [&](const json& entry) {
    for (const char* key : {"video", "label_id", "distance_m"}) {
      if (!entry.contains(key)) throw std::runtime_error(std::string("no ") + key);
    }
    if (a.truth_boxes && !entry.contains("boxes")) {
      throw std::runtime_error("no boxes (needed by --truth-boxes)");
    }
    entries.push_back(entry);
    return a.max_clips <= 0 || static_cast<int>(entries.size()) < a.max_clips;
  });
  if (!read) {
    std::cerr << "digfleet eval: " << read.error().message << '\n';
    return 1;
  }

  const int workers = std::max(1, std::min<int>(a.threads, static_cast<int>(entries.size())));
  perception::set_inference_threads(workers > 1 ? 1 : 2);
  std::vector<ClipResult> results(entries.size());
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  std::optional<std::string> failure;
  const ProgressPrinter progress("eval", a.quiet);
  auto worker = [&] {
    auto detector = make_detector(a.detector, "--detector");
    if (!detector) {
      std::lock_guard lock(mutex);
      failure = detector.error().message;
      return;
    }
    perception::AppearanceMotionEmbedder embedder;
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= static_cast<int>(entries.size())) return;
      {
        std::lock_guard lock(mutex);
        if (failure) return;
      }
      const json& e = entries[static_cast<std::size_t>(i)];
      const fs::path video = fs::path(a.data) / e["video"].get<std::string>();
      auto fail = [&](const std::string& message) {
        std::lock_guard lock(mutex);
        if (!failure) failure = message;
      };
      auto source = perception::open_video_file(video);
      if (!source) return fail(source.error().message);
      auto frames = perception::read_all(**source);
      if (!frames) return fail(frames.error().message);
      std::vector<cv::Mat> window;
      for (auto& f : *frames) window.push_back(std::move(f.image));
      if (window.empty()) return fail(video.string() + ": no frames");

      ClipResult& r = results[static_cast<std::size_t>(i)];
      r.truth = e["label_id"].get<int>();
      r.distance_m = e["distance_m"].get<double>();
      const auto started = std::chrono::steady_clock::now();
      const auto boxes = a.truth_boxes ? perception::manifest_boxes(e, window.size())
                                       : std::vector<std::optional<cv::Rect2d>>{};
      // --views-follow-whole: carried across the views, one for each model's front end.
      std::vector<perception::WindowMemory> clip_memories(models.size());
      // The camera's motion is measured once for the clip; each window chains its slice.
      const auto shifts = front_end.camera_motion.compensate
                              ? perception::scene_shifts(window, front_end.camera_motion)
                              : std::vector<cv::Point2d>{};
      auto classify_by = [&](std::size_t m, std::size_t start,
                             std::size_t count) -> Result<Prepared> {
        const std::vector<cv::Mat> part(window.begin() + static_cast<long>(start),
                                        window.begin() + static_cast<long>(start + count));
        auto offsets = shifts.empty()
                           ? std::vector<cv::Point2d>{}
                           : perception::window_offsets(
                                 std::span<const cv::Point2d>(shifts.data() + start, count),
                                 front_end.camera_motion);
        const EvaluatedModel& evaluated = models[m];
        if (!a.truth_boxes) {
          // A view of its own starts from nothing; one that follows the whole clip starts at the
          // person tracked before it and reuses the frames searched before it.
          perception::WindowMemory own;
          perception::WindowMemory& memory = a.views_follow_whole ? clip_memories[m] : own;
          memory.first_frame = static_cast<long>(start);
          memory.camera_offsets = std::move(offsets);
          return classify_window(part, **detector, embedder, evaluated.front_end, evaluated.model,
                                 a.inference, memory);
        }
        const std::vector<std::optional<cv::Rect2d>> part_boxes(
            boxes.begin() + static_cast<long>(start),
            boxes.begin() + static_cast<long>(start + count));
        return classify_window_with_boxes(part, part_boxes, embedder, evaluated.front_end,
                                          evaluated.model, a.inference, offsets);
      };
      // A window's answer: the first model's, its probabilities the mean over the models'.
      auto classify = [&](std::size_t start, std::size_t count) -> Result<Prepared> {
        auto first = classify_by(0, start, count);
        if (!first || models.size() == 1) return first;
        std::vector<perception::ClassProbabilities> each{first->prediction.probabilities};
        for (std::size_t m = 1; m < models.size(); ++m) {
          auto other = classify_by(m, start, count);
          if (!other) return other;
          each.push_back(other->prediction.probabilities);
        }
        first->prediction = perception::prediction_from(perception::mean_probabilities(each));
        return first;
      };
      // Each window is classified once: the views and the GSS windows share their starts.
      std::map<std::pair<std::size_t, std::size_t>, Prepared> classified;
      auto classify_once = [&](std::size_t start, std::size_t count) -> Result<Prepared> {
        const auto key = std::make_pair(start, count);
        if (const auto it = classified.find(key); it != classified.end()) return it->second;
        auto p = classify(start, count);
        if (p) classified.emplace(key, *p);
        return p;
      };
      const int n = static_cast<int>(window.size());
      auto whole = classify_once(0, window.size());
      if (!whole) return fail(video.string() + ": " + whole.error().message);
      std::vector<perception::ClassProbabilities> views{whole->prediction.probabilities};
      for (const int start : perception::view_starts(n, a.views)) {
        auto view = classify_once(static_cast<std::size_t>(start),
                                  static_cast<std::size_t>(a.views.view_frames));
        if (!view) return fail(video.string() + ": " + view.error().message);
        views.push_back(view->prediction.probabilities);
      }
      r.latency_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
              .count();
      const perception::Prediction clip =
          perception::prediction_from(perception::mean_probabilities(views));
      r.predicted = clip.label;
      r.probabilities = clip.probabilities;
      r.estimated_distance_m = whole->distance_m;
      r.person_found = whole->found;
      // GSS: sliding windows along the video, when it is longer than a window.
      if (a.gss_window > 0 && n > a.gss_window) {
        for (int start = 0; start + a.gss_window <= n; start += a.gss_stride) {
          auto p = classify_once(static_cast<std::size_t>(start),
                                 static_cast<std::size_t>(a.gss_window));
          if (!p) return fail(video.string() + ": " + p.error().message);
          r.window_probabilities.push_back(p->prediction.probabilities);
        }
      } else {
        r.window_probabilities.push_back(whole->prediction.probabilities);
      }
      const int finished = done.fetch_add(1) + 1;
      std::lock_guard lock(mutex);
      progress(finished, static_cast<int>(entries.size()));
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < workers; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) {
    std::cerr << "digfleet eval: " << *failure << '\n';
    return 1;
  }

  std::vector<int> truth, predicted;
  std::vector<double> distances, latencies;
  std::vector<std::vector<double>> scores;
  std::vector<std::vector<int>> windows;
  for (const ClipResult& r : results) {
    truth.push_back(r.truth);
    predicted.push_back(r.predicted);
    distances.push_back(r.distance_m);
    latencies.push_back(r.latency_ms);
    scores.emplace_back(r.probabilities.begin(), r.probabilities.end());
    std::vector<int>& labels = windows.emplace_back();
    for (const auto& window : r.window_probabilities)
      labels.push_back(perception::prediction_from(window).label);
  }
  const auto confusion = perception::confusion_matrix(truth, predicted, perception::kClassCount);
  json classes = json::array();
  for (int c = 0; c < perception::kClassCount; ++c) {
    classes.push_back(std::string(synth::gesture_name(static_cast<synth::Gesture>(c))));
  }
  json by_distance = json::array();
  for (const auto& band : perception::accuracy_by_distance(truth, predicted, distances)) {
    by_distance.push_back({{"min", band.min_m},
                           {"max", band.max_m},
                           {"clips", band.clips},
                           {"accuracy", band.accuracy}});
  }
  json out = {{"model", a.model},
              {"data", a.data},
              {"detector", a.truth_boxes ? std::string("truth (oracle boxes)") : a.detector.name},
              {"detector_setup", a.truth_boxes ? std::string() : detector_setup(a.detector)},
              {"boxes", a.per_frame_boxes ? "per-frame" : "steady"},
              {"candidate_tracks", a.truth_boxes ? 0 : a.candidate_tracks},
              {"views", a.views.views},
              {"view_frames", a.views.view_frames},
              {"views_follow_whole", a.views_follow_whole},
              {"mirror", a.inference.mirror},
              {"flow_preset", perception::flow_preset_name(front_end.tensor.flow_preset)},
              {"compensate_camera_motion", front_end.camera_motion.compensate},
              {"accuracy", perception::success_rate(truth, predicted)},
              {"dwa", perception::distance_weighted_accuracy(truth, predicted, distances)},
              {"dwa_normalization", "sum(I w) / sum(w), w = 1 + 1.6 (d - 2) / 28"},
              {"gss", perception::gesture_stability_score(windows, truth)},
              {"gss_window_frames", a.gss_window},
              {"gss_stride_frames", a.gss_stride},
              {"f1_macro", perception::macro_f1(confusion)},
              {"map", perception::mean_average_precision(scores, truth, perception::kClassCount)},
              {"clips", results.size()},
              {"classes", classes},
              {"confusion", confusion},
              {"by_distance", by_distance},
              {"latency_ms",
               {{"mean", std::accumulate(latencies.begin(), latencies.end(), 0.0) /
                             double(latencies.size())},
                {"p50", percentile(latencies, 0.5)},
                {"p95", percentile(latencies, 0.95)}}}};
  if (!a.and_models.empty()) out["and_models"] = a.and_models;
  int found = 0;
  std::vector<double> distance_errors;
  for (const ClipResult& r : results) {
    if (!r.person_found) continue;
    ++found;
    distance_errors.push_back(std::abs(r.estimated_distance_m - r.distance_m) / r.distance_m);
  }
  out["person_found_rate"] = double(found) / double(results.size());
  out["distance_error_median"] = percentile(distance_errors, 0.5);
  // Accuracy by each condition the manifest records (the paper's condition tables).
  for (const char* key : {"environment", "lighting", "clutter", "degradation", "sensor"}) {
    std::map<std::string, std::pair<int, int>> groups;  // value -> (clips, right)
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (!entries[i].contains(key)) continue;
      auto& g = groups[entries[i][key].get<std::string>()];
      ++g.first;
      g.second += results[i].truth == results[i].predicted ? 1 : 0;
    }
    json table = json::object();
    for (const auto& [value, g] : groups) {
      table[value] = {{"clips", g.first}, {"accuracy", double(g.second) / g.first}};
    }
    out[std::string("by_") + key] = table;
  }

  if (!a.plots.empty()) {
    std::error_code ec;
    fs::create_directories(a.plots, ec);
    draw_confusion(confusion, fs::path(a.plots) / "confusion.png");
    draw_accuracy_by_distance(by_distance, fs::path(a.plots) / "accuracy_by_distance.png");
  }
  if (!a.json_out.empty()) {
    std::ofstream file(a.json_out);
    if (!(file << out.dump(2) << '\n')) {
      std::cerr << "digfleet eval: --json " << a.json_out << ": cannot write\n";
      return 1;
    }
  }
  if (!a.predictions.empty()) {
    std::ofstream file(a.predictions);
    for (std::size_t i = 0; i < results.size() && file; ++i) {
      const ClipResult& r = results[i];
      file << json{{"video", entries[i]["video"]},
                   {"truth", r.truth},
                   {"predicted", r.predicted},
                   {"distance_m", r.distance_m},
                   {"probabilities", r.probabilities},
                   {"window_probabilities", r.window_probabilities}}
                  .dump()
           << '\n';
    }
    if (!file) {
      std::cerr << "digfleet eval: --predictions " << a.predictions << ": cannot write\n";
      return 1;
    }
  }
  if (!a.card.empty()) {
    json card;
    if (std::ifstream in(a.card); in) {
      try {
        card = json::parse(in);
      } catch (const json::exception& e) {
        std::cerr << "digfleet eval: --card " << a.card << ": " << e.what() << '\n';
        return 1;
      }
    }
    json summary = out;
    summary.erase("confusion");
    summary.erase("classes");
    card["test"][fs::path(a.data).filename().string()] = summary;
    std::ofstream(a.card) << card.dump(2) << '\n';
  }
  std::printf(
      "eval: %zu clips, accuracy %.4f, DWA %.4f, GSS %.4f, F1 %.4f, mAP %.4f, %.0f ms/clip\n",
      results.size(), out["accuracy"].get<double>(), out["dwa"].get<double>(),
      out["gss"].get<double>(), out["f1_macro"].get<double>(), out["map"].get<double>(),
      out["latency_ms"]["mean"].get<double>());
  return 0;
}

}  // namespace

Action add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArguments>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate a model on a dataset through the full pipeline from the video files");
  cmd->add_option("--model", args->model, "Model file (DiG-Net, a baseline or the pose route)")
      ->capture_default_str();
  cmd->add_option("--and-model", args->and_models,
                  "Models averaged with --model: each window's class probabilities, the mean "
                  "over the models, each through its own front end (repeatable)");
  cmd->add_option("--data", args->data, "Dataset folder with manifest.jsonl")->required();
  cmd->add_option("--json", args->json_out, "Write the metrics JSON here");
  cmd->add_option("--plots", args->plots, "Write confusion.png and accuracy_by_distance.png here");
  cmd->add_option("--card", args->card, "Add the metrics to this model card (MODEL.json)");
  cmd->add_option("--predictions", args->predictions,
                  "Write each clip's class probabilities here (JSON lines; whole clip and each "
                  "GSS window)");
  add_detector_options(cmd, args->detector, "--detector",
                       "Person detector: cnn, range, hog or dnn");
  cmd->add_option("--threads", args->threads, "Clips evaluated in parallel")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--views", args->views.views,
                  "Views averaged for a clip's prediction: the whole clip and views - 1 "
                  "sub-windows (1: the whole clip only)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--view-frames", args->views.view_frames, "Frames per sub-window view")
      ->capture_default_str()
      ->check(CLI::Range(8, 10000));
  cmd->add_option("--views-follow-whole", args->views_follow_whole,
                  "on or off: the views (and GSS windows) after the whole clip start at the "
                  "person its window tracked and reuse the frames searched before them, as a "
                  "stream's windows do (cheaper); off: each searches from its first frame")
      ->default_str(args->views_follow_whole ? "on" : "off");
  cmd->add_flag("--mirror", args->inference.mirror,
                "Classify each window and its mirror image (move-left and move-right swapped) and "
                "average the two");
  cmd->add_option("--gss-window", args->gss_window, "GSS: frames per sliding window (0: off)")
      ->capture_default_str();
  cmd->add_option("--gss-stride", args->gss_stride, "GSS: frames between windows")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-clips", args->max_clips, "Evaluate only the first N clips (0: all)");
  cmd->add_flag("--per-frame-boxes", args->per_frame_boxes,
                "Crop at each frame's box as detected or given (the boxes are steadied otherwise)");
  cmd->add_option(
         "--candidate-tracks", args->candidate_tracks,
         "Detections of a window's first whole-frame search each followed through its "
         "frames before the track with the best mean score is kept (1: the best detection)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->add_flag("--truth-boxes", args->truth_boxes,
                "Crop at the manifest's person boxes instead of detecting (an oracle bound)");
  add_flow_preset_option(cmd, args->flow_preset);
  add_camera_motion_option(cmd, args->compensate_camera_motion);
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  return [args] { return run_eval(*args); };
}

}  // namespace digfleet::app
