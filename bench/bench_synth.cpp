// Generator throughput: 84-frame 640x480 clips rendered and JPEG-encoded at quality 80 (as the
// MJPEG writer does) on one core. Reports clips per second and bytes per clip. Run:
// build/bench/bench_synth

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "digfleet/synth/clip.hpp"

namespace {

using digfleet::synth::ClipRequest;

void run_clips(benchmark::State& state, ClipRequest base) {
  cv::setNumThreads(1);
  const auto mocap =
      digfleet::synth::MocapLibrary::load(std::string(DIGFLEET_SHARED_DIR) + "/data/mocap/cmu");
  int index = 0;
  double bytes = 0;
  int clips = 0;
  for (auto _ : state) {
    ClipRequest r = base;
    r.index = index++;
    auto plan = digfleet::synth::plan_clip(r, mocap.ok() ? &*mocap : nullptr);
    if (!plan) {
      state.SkipWithError(plan.error().message.c_str());
      return;
    }
    std::vector<std::uint8_t> encoded;
    const auto status =
        digfleet::synth::render_clip(*plan, [&](int, const digfleet::synth::RenderedFrame& frame) {
          cv::imencode(".jpg", frame.image, encoded, {cv::IMWRITE_JPEG_QUALITY, 80});
          bytes += static_cast<double>(encoded.size());
          return digfleet::Status::success();
        });
    benchmark::DoNotOptimize(status.ok());
    ++clips;
  }
  state.counters["clips_per_s"] = benchmark::Counter(clips, benchmark::Counter::kIsRate);
  state.counters["MB_per_clip"] = bytes / std::max(clips, 1) / 1e6;
}

// The default mix of the dataset: every class, 2..30 m, random conditions.
void BM_ClipDefaultMix(benchmark::State& state) {
  run_clips(state, ClipRequest{});
}
BENCHMARK(BM_ClipDefaultMix)->Unit(benchmark::kMillisecond)->Iterations(26)->UseRealTime();

// Clean conditions, the cheapest clips.
void BM_ClipClean(benchmark::State& state) {
  ClipRequest r;
  r.clutter = r.degradation = r.sensor = digfleet::synth::Level::kNone;
  run_clips(state, r);
}
BENCHMARK(BM_ClipClean)->Unit(benchmark::kMillisecond)->Iterations(13)->UseRealTime();

// The worst case: severe clutter, degradation and sensor noise.
void BM_ClipSevere(benchmark::State& state) {
  ClipRequest r;
  r.clutter = r.degradation = r.sensor = digfleet::synth::Level::kSevere;
  run_clips(state, r);
}
BENCHMARK(BM_ClipSevere)->Unit(benchmark::kMillisecond)->Iterations(13)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
