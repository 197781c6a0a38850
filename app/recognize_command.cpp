// digfleet recognize: streaming gesture recognition from a video file or a camera, with the
// interpreter's token segmentation on top.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "detector_choice.hpp"
#include "digfleet/perception/stream_recognizer.hpp"
#include "digfleet/perception/video_source.hpp"
#include "digfleet/synth/gesture.hpp"
#include "flow_option.hpp"
#include "stream_video.hpp"

namespace digfleet::app {
namespace {

using json = nlohmann::json;

struct RecognizeArguments {
  std::string model = DIGFLEET_DEFAULT_MODEL;
  std::string video;
  int camera = -1;
  std::string json_out;
  DetectorChoice detector;
  perception::RecognizerConfig recognizer;
  double max_seconds = 0;  // camera: stop after this long (0: until the stream ends)
  bool quiet = false;
};

std::string name_of(int gesture) {
  return std::string(synth::gesture_name(static_cast<synth::Gesture>(gesture)));
}

int run_recognize(RecognizeArguments& a) {
  if (a.video.empty() == (a.camera < 0)) {
    std::cerr << "digfleet recognize: give exactly one of --video FILE and --camera N\n";
    return 2;
  }
  auto detector = make_detector(a.detector, "--detector");
  if (!detector) {
    std::cerr << "digfleet recognize: " << detector.error().message << '\n';
    return 2;
  }
  auto recognizer = perception::StreamRecognizer::create(a.model, *detector, a.recognizer);
  if (!recognizer) {
    std::cerr << "digfleet recognize: --model " << recognizer.error().message << '\n';
    return 1;
  }
  auto source =
      a.video.empty() ? perception::open_camera(a.camera) : perception::open_video_file(a.video);
  if (!source) {
    std::cerr << "digfleet recognize: " << (a.video.empty() ? "--camera " : "--video ")
              << source.error().message << '\n';
    return 1;
  }
  json windows = json::array(), tokens = json::array();
  StreamCallbacks callbacks;
  callbacks.on_window = [&](const perception::WindowScores& scores) {
    windows.push_back({{"t", scores.time_s},
                       {"label", name_of(scores.label)},
                       {"confidence", scores.confidence},
                       {"person", scores.person_found},
                       {"distance_m", scores.distance_m},
                       {"latency_ms", scores.latency_ms}});
    if (!a.quiet) {
      std::printf("window %6.2f s  %-12s %.2f  %s%.1f m  %.0f ms\n", scores.time_s,
                  name_of(scores.label).c_str(), scores.confidence,
                  scores.person_found ? "" : "(no person) ", scores.distance_m, scores.latency_ms);
    }
  };
  callbacks.on_token = [&](const interpreter::GestureToken& t) {
    tokens.push_back({{"label", name_of(t.gesture)},
                      {"start", t.start_s},
                      {"end", t.end_s},
                      {"confidence", t.confidence}});
    if (!a.quiet) {
      std::printf("token %-12s %6.2f-%6.2f s  %.2f\n", name_of(t.gesture).c_str(), t.start_s,
                  t.end_s, t.confidence);
    }
  };
  const auto streamed = stream_video(**source, *recognizer, a.recognizer.streaming.stride,
                                     interpreter::SegmenterConfig{}, a.max_seconds, callbacks);
  if (!streamed) {
    std::cerr << "digfleet recognize: " << streamed.error().message << '\n';
    return 1;
  }
  const int frames = streamed->frames;
  if (!a.json_out.empty()) {
    const json out = {{"source", (*source)->name()},
                      {"fps", (*source)->fps()},
                      {"frames", frames},
                      {"window_frames", a.recognizer.streaming.window_frames},
                      {"stride_frames", a.recognizer.streaming.stride},
                      {"average_windows", a.recognizer.average_windows},
                      {"windows", windows},
                      {"tokens", tokens}};
    std::ofstream file(a.json_out);
    if (!(file << out.dump(2) << '\n')) {
      std::cerr << "digfleet recognize: --json " << a.json_out << ": cannot write\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

Action add_recognize_command(CLI::App& app) {
  auto args = std::make_shared<RecognizeArguments>();
  CLI::App* cmd =
      app.add_subcommand("recognize", "Stream gesture recognition from a video or a camera");
  cmd->add_option("--model", args->model, "DiG-Net model file")->capture_default_str();
  cmd->add_option("--video", args->video, "Video file");
  cmd->add_option("--camera", args->camera, "Camera index");
  cmd->add_option("--json", args->json_out, "Write windows and tokens here");
  add_detector_options(cmd, args->detector, "--detector",
                       "Person detector: cnn, range, hog or dnn");
  cmd->add_option("--window", args->recognizer.streaming.window_frames, "n: frames per window")
      ->capture_default_str()
      ->check(CLI::Range(8, 1000));
  cmd->add_option("--stride", args->recognizer.streaming.stride, "Frames between windows")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--average-windows", args->recognizer.average_windows,
                  "Emit the mean of the last N windows that found the person")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--crop-reuse", args->recognizer.streaming.crop_reuse_tolerance_px,
                  "Reuse a frame's crop and flow from an earlier window when its square moved by "
                  "at most this many crop pixels (0: every window exact)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 8.0));
  cmd->add_option("--threads", args->recognizer.threads, "libtorch threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  add_flow_preset_option(cmd, args->recognizer.flow_preset);
  add_camera_motion_option(cmd, args->recognizer.compensate_camera_motion);
  cmd->add_option("--max-seconds", args->max_seconds, "Stop after this many seconds of stream");
  cmd->add_flag("--quiet", args->quiet, "Only errors (and the JSON)");
  return [args] { return run_recognize(*args); };
}

}  // namespace digfleet::app
