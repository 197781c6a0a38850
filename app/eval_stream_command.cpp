// digfleet eval-stream: a DiG-Net model on generated gesture sequences (`digfleet synth
// --sequence K`) through the streaming recognizer and the token segmenter, as a robot's camera
// feeds them. Its windows start and end anywhere in a gesture and hold the pauses between
// gestures, which `digfleet eval`'s one-gesture clips never do. The tokens are scored against the
// manifest's segments as the scenarios score theirs (scenarios/metrics.hpp): sequence and token
// accuracy, the token errors by class (a false stop is an insertion of stop), by distance band
// and by condition, and how long after a gesture's end its token ends.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "detector_choice.hpp"
#include "digfleet/interpreter/vocabulary.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/scenarios/metrics.hpp"
#include "digfleet/scenarios/runner.hpp"
#include "flow_option.hpp"
#include "json_lines.hpp"
#include "progress.hpp"
#include "stream_video.hpp"

namespace digfleet::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct EvalStreamArguments {
  std::string model = DIGFLEET_DEFAULT_MODEL;
  std::string data, json_out;
  DetectorChoice detector;
  perception::RecognizerConfig recognizer;
  interpreter::SegmenterConfig segmenter;
  // Settings scored from the same windows: every mean length with every entry threshold.
  std::vector<int> average_windows = {perception::RecognizerConfig{}.average_windows};
  std::vector<double> enter_thresholds = {interpreter::SegmenterConfig{}.enter_threshold};
  int threads = 2;  // videos streamed at once
  int max_clips = 0;
  bool quiet = false;
};

// A manifest line as the stream test needs it.
struct SequenceVideo {
  fs::path video;
  std::string name;  // as the manifest gives it
  std::vector<int> expected;
  std::vector<double> segment_end_s;  // s, the end of each expected gesture
  double signed_s = 0;                // s of the video inside a gesture
  double distance_m = 0;
  double fps = 0;
  std::string condition;  // environment/lighting/clutter/degradation
};

Result<SequenceVideo> parse_entry(const json& e, const fs::path& data) {
  SequenceVideo v;
  for (const char* key : {"video", "segments", "distance_m", "fps"}) {
    if (!e.contains(key)) return Error{std::string("no ") + key};
  }
  v.name = e["video"].get<std::string>();
  v.video = data / v.name;
  v.distance_m = e["distance_m"].get<double>();
  const double fps = v.fps = e["fps"].get<double>();
  if (!(fps > 0)) return Error{"fps: must be positive"};
  for (const json& s : e["segments"]) {
    const std::string label = s.at("label").get<std::string>();
    const auto id = interpreter::gesture_id(label);
    if (!id) return Error{"segments: unknown gesture '" + label + "'"};
    if (*id == interpreter::kNullGesture) continue;
    const int start = s.at("start_frame").get<int>(), end = s.at("end_frame").get<int>();
    v.expected.push_back(*id);
    v.segment_end_s.push_back(end / fps);
    v.signed_s += std::max(0, end - start) / fps;
  }
  for (const char* key : {"environment", "lighting", "clutter", "degradation"}) {
    if (!v.condition.empty()) v.condition += "/";
    v.condition += e.value(key, std::string("?"));
  }
  return v;
}

struct StreamOutcome {
  StreamedVideo streamed;
  double duration_s = 0;
  double wall_s = 0;
};

std::vector<int> token_classes(const std::vector<interpreter::GestureToken>& tokens) {
  std::vector<int> out;
  for (const auto& t : tokens) out.push_back(t.gesture);
  return out;
}

// Each matched token's end less its gesture's end (s).
std::vector<double> end_delays(const SequenceVideo& v,
                               const std::vector<interpreter::GestureToken>& tokens) {
  std::vector<double> out;
  const auto alignment = scenarios::align_tokens(v.expected, token_classes(tokens));
  for (const auto& [i, j] : scenarios::matched_indices(alignment)) {
    out.push_back(tokens[j].end_s - v.segment_end_s[i]);
  }
  return out;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(k, values.size() - 1)];
}

json token_list(const std::vector<interpreter::GestureToken>& tokens) {
  json out = json::array();
  for (const auto& t : tokens) {
    out.push_back({{"label", std::string(interpreter::gesture_name(t.gesture))},
                   {"start", t.start_s},
                   {"end", t.end_s},
                   {"confidence", t.confidence}});
  }
  return out;
}

// The segmenter of a sweep's setting: the configured one entering at `enter`, leaving at the
// default hysteresis below it (0.2), and stop entering at no higher a threshold than the rest.
interpreter::SegmenterConfig segmenter_for(interpreter::SegmenterConfig c, double enter,
                                           double window_period_s) {
  const interpreter::SegmenterConfig defaults;
  c.enter_threshold = enter;
  c.exit_threshold = std::max(0.0, enter - (defaults.enter_threshold - defaults.exit_threshold));
  c.stop_enter_threshold = std::min(defaults.stop_enter_threshold, enter);
  c.window_period_s = window_period_s;
  return c;
}

// Every video's tokens under one setting, scored.
struct Scored {
  std::vector<scenarios::RunSummary> runs;
  scenarios::Evaluation evaluation;
  std::vector<double> delays;  // s, matched tokens' ends less their gestures' ends
  json run_list = json::array();
};

Scored score(const std::vector<SequenceVideo>& videos, const std::vector<StreamOutcome>& outcomes,
             int average_windows, const interpreter::SegmenterConfig& segmenter) {
  Scored out;
  for (std::size_t i = 0; i < videos.size(); ++i) {
    const SequenceVideo& v = videos[i];
    const StreamOutcome& o = outcomes[i];
    const auto tokens = segment_windows(o.streamed.windows, average_windows, segmenter);
    scenarios::RunSummary r;
    r.scenario = v.name;
    r.expected_tokens = v.expected;
    r.recognized_tokens = token_classes(tokens);
    r.sequence_correct = scenarios::sequence_correct(r.expected_tokens, r.recognized_tokens);
    r.sim_time_s = o.duration_s;
    r.null_time_s = std::max(0.0, o.duration_s - v.signed_s);
    r.distance_m = v.distance_m;
    r.condition = v.condition;
    r.wall_time_s = o.wall_s;
    out.runs.push_back(r);
    for (const double d : end_delays(v, tokens)) out.delays.push_back(d);
    json expected = json::array();
    for (const int g : v.expected) expected.push_back(std::string(interpreter::gesture_name(g)));
    out.run_list.push_back({{"video", v.name},
                            {"distance_m", v.distance_m},
                            {"condition", v.condition},
                            {"expected_tokens", expected},
                            {"recognized", token_list(tokens)},
                            {"sequence_correct", r.sequence_correct}});
  }
  out.evaluation = scenarios::evaluate_runs(out.runs, {0, 5, 10, 15, 20, 25, 30, 40, 50});
  return out;
}

int run_eval_stream(EvalStreamArguments& a) {
  if (auto valid = interpreter::validate(a.segmenter); !valid) {
    std::cerr << "digfleet eval-stream: segmenter " << valid.error().message << '\n';
    return 2;
  }
  if (auto probe = make_detector(a.detector, "--detector"); !probe) {
    std::cerr << "digfleet eval-stream: " << probe.error().message << '\n';
    return 2;
  }
  const fs::path manifest_path = fs::path(a.data) / "manifest.jsonl";
  if (!fs::exists(manifest_path)) {
    std::cerr << "digfleet eval-stream: --data " << a.data << ": no manifest.jsonl\n";
    return 1;
  }
  std::vector<SequenceVideo> videos;
  const Status read = read_json_lines(manifest_path, [&](const json& entry) {
    Result<SequenceVideo> v = parse_entry(entry, a.data);
    if (!v) throw std::runtime_error(v.error().message);
    videos.push_back(std::move(*v));
    return a.max_clips <= 0 || static_cast<int>(videos.size()) < a.max_clips;
  });
  if (!read) {
    std::cerr << "digfleet eval-stream: " << read.error().message << '\n';
    return 1;
  }
  if (videos.empty()) {
    std::cerr << "digfleet eval-stream: " << manifest_path.string() << ": no videos\n";
    return 1;
  }

  // One model for every worker and video (its inference is const), one libtorch thread each.
  auto loaded = perception::GestureModel::load(a.model);
  if (!loaded) {
    std::cerr << "digfleet eval-stream: --model " << loaded.error().message << '\n';
    return 1;
  }
  const auto model = std::make_shared<const perception::GestureModel>(std::move(*loaded));
  perception::set_inference_threads(1);
  const int workers = std::max(1, std::min<int>(a.threads, static_cast<int>(videos.size())));
  std::vector<StreamOutcome> outcomes(videos.size());
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  std::optional<std::string> failure;
  const ProgressPrinter progress("eval-stream", a.quiet);
  const auto started = std::chrono::steady_clock::now();
  auto worker = [&] {
    auto fail = [&](const std::string& message) {
      std::lock_guard lock(mutex);
      if (!failure) failure = message;
    };
    auto detector = make_detector(a.detector, "--detector");
    if (!detector) return fail(detector.error().message);
    while (true) {
      const int i = next.fetch_add(1);
      if (i >= static_cast<int>(videos.size())) return;
      {
        std::lock_guard lock(mutex);
        if (failure) return;
      }
      const SequenceVideo& v = videos[static_cast<std::size_t>(i)];
      const auto video_started = std::chrono::steady_clock::now();
      auto source = perception::open_video_file(v.video);
      if (!source) return fail(source.error().message);
      // A fresh recognizer state for each video: no window reaches across two of them.
      perception::StreamRecognizer fresh(model, *detector, a.recognizer);
      auto streamed =
          stream_video(**source, fresh, a.recognizer.streaming.stride, a.segmenter, 0.0);
      if (!streamed) return fail(streamed.error().message);
      StreamOutcome& out = outcomes[static_cast<std::size_t>(i)];
      out.duration_s = streamed->frames / (*source)->fps();
      out.streamed = std::move(*streamed);
      out.wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - video_started).count();
      progress(++done, static_cast<int>(videos.size()));
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) {
    std::cerr << "digfleet eval-stream: " << *failure << '\n';
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  const double window_period_s = a.recognizer.streaming.stride / videos.front().fps;
  std::vector<Scored> scored;
  json sweep = json::array();
  for (const int average : a.average_windows) {
    for (const double enter : a.enter_thresholds) {
      const interpreter::SegmenterConfig segmenter =
          segmenter_for(a.segmenter, enter, window_period_s);
      scored.push_back(score(videos, outcomes, average, segmenter));
      const Scored& s = scored.back();
      sweep.push_back(
          {{"average_windows", average},
           {"enter_threshold", segmenter.enter_threshold},
           {"exit_threshold", segmenter.exit_threshold},
           {"stop_enter_threshold", segmenter.stop_enter_threshold},
           {"sequence_accuracy", s.evaluation.sequence_accuracy},
           {"token_accuracy", s.evaluation.token_accuracy},
           {"substitutions", s.evaluation.substitutions},
           {"deletions", s.evaluation.deletions},
           {"insertions", s.evaluation.insertions},
           {"stop_insertions", s.evaluation.insertions_by_class[interpreter::kStopGesture]},
           {"token_end_delay_median_s", quantile(s.delays, 0.5)}});
    }
  }
  const Scored& first = scored.front();
  const scenarios::Evaluation& e = first.evaluation;
  double stream_s = 0, null_s = 0;
  long long frames = 0;
  int expected_count = 0, recognized_count = 0;
  for (std::size_t i = 0; i < videos.size(); ++i) {
    stream_s += outcomes[i].duration_s;
    null_s += first.runs[i].null_time_s;
    frames += outcomes[i].streamed.frames;
    expected_count += static_cast<int>(first.runs[i].expected_tokens.size());
    recognized_count += static_cast<int>(first.runs[i].recognized_tokens.size());
  }
  json out = {
      {"model", a.model},
      {"data", a.data},
      {"videos", static_cast<int>(videos.size())},
      {"sequences", e.sequences},
      {"sequence_accuracy", e.sequence_accuracy},
      {"token_accuracy", e.token_accuracy},
      {"expected_tokens", expected_count},
      {"recognized_tokens", recognized_count},
      {"false_tokens_per_minute_of_pause", null_s > 0 ? e.insertions / (null_s / 60.0) : 0.0},
      {"token_end_delay_s",
       {{"median", quantile(first.delays, 0.5)},
        {"p90", quantile(first.delays, 0.9)},
        {"tokens", static_cast<int>(first.delays.size())}}},
      {"stream_s", stream_s},
      {"window_frames", a.recognizer.streaming.window_frames},
      {"stride_frames", a.recognizer.streaming.stride},
      {"average_windows", a.average_windows.front()},
      {"segmenter", sweep.front()},
      {"stop_enter_windows", a.segmenter.stop_enter_windows},
      {"compensate_camera_motion", a.recognizer.compensate_camera_motion},
      {"seconds", seconds},
      {"frames_per_second", seconds > 0 ? static_cast<double>(frames) / seconds : 0.0},
      {"runs", first.run_list}};
  out.update(json::parse(scenarios::token_breakdown_json(e)));
  if (sweep.size() > 1) out["sweep"] = sweep;
  std::ofstream file(a.json_out);
  if (!(file << out.dump(2) << '\n')) {
    std::cerr << "digfleet eval-stream: --json " << a.json_out << ": cannot write\n";
    return 1;
  }
  std::printf(
      "eval-stream: %zu videos, sequences %.4f, tokens %.4f (%d expected: %d substituted, %d "
      "missed, %d inserted, %d of them stop), %.0f frames/s\n",
      videos.size(), e.sequence_accuracy, e.token_accuracy, expected_count, e.substitutions,
      e.deletions, e.insertions, e.insertions_by_class[interpreter::kStopGesture],
      out["frames_per_second"].get<double>());
  if (sweep.size() > 1 && !a.quiet) {
    for (const json& row : sweep) {
      std::printf("  average %2d, enter %.2f: sequences %.4f, tokens %.4f (%d, %d, %d; %d stop)\n",
                  row["average_windows"].get<int>(), row["enter_threshold"].get<double>(),
                  row["sequence_accuracy"].get<double>(), row["token_accuracy"].get<double>(),
                  row["substitutions"].get<int>(), row["deletions"].get<int>(),
                  row["insertions"].get<int>(), row["stop_insertions"].get<int>());
    }
  }
  return 0;
}

}  // namespace

Action add_eval_stream_command(CLI::App& app) {
  auto args = std::make_shared<EvalStreamArguments>();
  CLI::App* cmd = app.add_subcommand(
      "eval-stream",
      "Score a model's streamed tokens on generated gesture sequences (synth --sequence K)");
  cmd->add_option("--data", args->data, "Dataset folder with manifest.jsonl")->required();
  cmd->add_option("--model", args->model, "DiG-Net model file")->capture_default_str();
  cmd->add_option("--json", args->json_out, "Write the metrics and each video's tokens here")
      ->required();
  add_detector_options(cmd, args->detector, "--detector",
                       "Person detector: cnn, range, hog or dnn");
  cmd->add_option("--threads", args->threads, "Videos streamed at once (one thread each)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--max-clips", args->max_clips, "Only the first N videos (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--average-windows", args->average_windows,
                  "Tokens from the mean of the last N windows that found the person; a list "
                  "(8,4,2) scores each from the same windows")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--enter-threshold", args->enter_thresholds,
                  "Probability that starts a token (leaving 0.2 below it, stop at most 0.5); a "
                  "list scores each")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(0.05, 1.0));
  cmd->add_option("--window", args->recognizer.streaming.window_frames, "n: frames per window")
      ->capture_default_str()
      ->check(CLI::Range(8, 1000));
  cmd->add_option("--stop-enter-windows", args->segmenter.stop_enter_windows,
                  "Windows above the stop threshold that start a stop token")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  add_camera_motion_option(cmd, args->recognizer.compensate_camera_motion);
  cmd->add_flag("--quiet", args->quiet, "No progress bar");
  return [args] { return run_eval_stream(*args); };
}

}  // namespace digfleet::app
