// DiG-Net recognition cost: milliseconds per recognition window for 8, 16, 32 and 84-frame
// windows at 640x480 (front end + model; the paper's table tab:realtime_results) on one and two
// threads, the model alone, and the end-to-end frames per second of the streaming recognizer
// (window 84, a window every 4 frames) on a 640x480 video.
// Run: build/bench/bench_recognizer [MODEL]   (default: models/dignet.pt, with the cnn detector)

#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>

#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/front_end.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/stream_recognizer.hpp"
#include "digfleet/synth/clip.hpp"

namespace {

using namespace digfleet;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::vector<cv::Mat> render_window(int frames) {
  synth::ClipRequest r;
  r.seed = 2;
  r.index = 4;
  r.distance_m = 15.0;
  r.frames = frames;
  auto plan = synth::plan_clip(r, nullptr);
  std::vector<cv::Mat> out;
  (void)synth::render_clip(*plan, [&](int, const synth::RenderedFrame& f) {
    out.push_back(f.image.clone());
    return Status::success();
  });
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string model_file = argc > 1 ? argv[1] : std::string(DIGFLEET_SHIPPED_MODEL);
  auto loaded = perception::GestureModel::load(model_file);
  if (!loaded) {
    std::fprintf(stderr, "bench_recognizer: %s\n", loaded.error().message.c_str());
    return 1;
  }
  auto model = std::make_shared<const perception::GestureModel>(std::move(*loaded));
  auto detector_made = perception::make_cnn_detector(DIGFLEET_SHIPPED_CNN_DETECTOR);
  if (!detector_made) {
    std::fprintf(stderr, "bench_recognizer: %s\n", detector_made.error().message.c_str());
    return 1;
  }
  std::shared_ptr<perception::PersonDetector> detector = std::move(*detector_made);
  const perception::FrontEndConfig front_end = perception::front_end_for(model->config());
  perception::AppearanceMotionEmbedder embedder;
  const std::vector<cv::Mat> clip = render_window(84);

  std::printf("model %s: %lld parameters, T = %d, S = %d\n", model_file.c_str(),
              static_cast<long long>(model->parameter_count()), model->config().frames,
              model->config().size);
  std::printf("%-8s %-8s %12s %12s %12s %12s\n", "threads", "window", "front ms", "model ms",
              "total ms", "windows/s");
  const int repeats = 5;
  for (int threads : {1, 2}) {
    cv::setNumThreads(threads);
    perception::set_inference_threads(threads);
    for (int n : {8, 16, 32, 84}) {
      if (n < model->config().frames) {  // a window must hold the model's T frames
        std::printf("%-8d %-8d %12s\n", threads, n, "(under T)");
        continue;
      }
      const std::vector<cv::Mat> window(clip.begin(), clip.begin() + n);
      double front_ms = 0, model_ms = 0;
      for (int r = 0; r <= repeats; ++r) {  // the first run warms up
        auto start = Clock::now();
        auto tensor = perception::window_to_tensor(window, *detector, embedder, front_end);
        const double f = ms_since(start);
        if (!tensor) {
          std::fprintf(stderr, "bench_recognizer: %s\n", tensor.error().message.c_str());
          return 1;
        }
        start = Clock::now();
        auto prediction = model->predict(*tensor);
        const double m = ms_since(start);
        if (r > 0) front_ms += f, model_ms += m;
      }
      front_ms /= repeats;
      model_ms /= repeats;
      std::printf("%-8d %-8d %12.1f %12.1f %12.1f %12.1f\n", threads, n, front_ms, model_ms,
                  front_ms + model_ms, 1000.0 / (front_ms + model_ms));
    }
  }

  // End to end: the streaming recognizer over a 640x480 stream (frames rendered beforehand).
  for (int threads : {1, 2}) {
    cv::setNumThreads(threads);
    perception::RecognizerConfig config;
    config.threads = threads;
    perception::set_inference_threads(threads);
    perception::StreamRecognizer recognizer(model, detector, config);
    int windows = 0;
    const int frames = 3 * static_cast<int>(clip.size());
    const auto start = Clock::now();
    for (int i = 0; i < frames; ++i) {
      if (recognizer.push(clip[static_cast<std::size_t>(i) % clip.size()], i / 21.0)) ++windows;
    }
    const double seconds = ms_since(start) / 1000.0;
    std::printf(
        "stream (window 84, stride 4), %d thread(s): %d frames, %d windows, %.1f frames/s\n",
        threads, frames, windows, frames / seconds);
  }
  return 0;
}
