// Front-end cost per clip tensor for an 84-frame 640x480 window on one core, split by stage:
// frame selection (embedding + K-means), person detection on the 8 representative frames (+ the
// tracker; a cold window starts candidate tracks, BM_FrontEndCnn/N), and crops + DIS flow + depth.
// The *Tracked runs are windows of a stream whose person
// was seen in the window before (the streaming front end carries the box), which spares the
// whole-frame search of the first frame. BM_SceneShift/S is the camera's motion measured for one
// frame at S % of its size. Run: build/bench/bench_perception

#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <optional>

#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/frame_selection.hpp"
#include "digfleet/perception/front_end.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/range_detector.hpp"
#include "digfleet/synth/clip.hpp"

namespace {

using namespace digfleet;

const std::vector<cv::Mat>& window() {
  static const std::vector<cv::Mat> frames = [] {
    synth::ClipRequest r;
    r.seed = 2;
    r.index = 4;
    r.distance_m = 12.0;
    auto plan = synth::plan_clip(r, nullptr);
    std::vector<cv::Mat> out;
    (void)synth::render_clip(*plan, [&](int, const synth::RenderedFrame& f) {
      out.push_back(f.image.clone());
      return Status::success();
    });
    return out;
  }();
  return frames;
}

// Every run is on one core: OpenCV's and libtorch's (the cnn detector's) thread pools.
void use_one_core() {
  cv::setNumThreads(1);
  perception::set_inference_threads(1);
}

void run(benchmark::State& state, perception::PersonDetector& detector, bool tracked = false,
         int candidate_tracks = perception::AcquisitionConfig{}.candidate_tracks) {
  use_one_core();
  perception::FrontEndConfig config;
  config.search.acquisition.candidate_tracks = candidate_tracks;
  perception::AppearanceMotionEmbedder embedder;
  // A tracked run carries the person's box from window to window, and numbers each window's
  // frames anew so that no frame's detections are remembered: every window is searched in full.
  perception::WindowMemory memory;
  perception::WindowMemory* carried = tracked ? &memory : nullptr;
  const long window_frames = static_cast<long>(window().size());
  if (tracked)
    (void)perception::window_to_tensor(window(), detector, embedder, config, nullptr, carried);
  perception::FrontEndTimings sum;
  int n = 0;
  for (auto _ : state) {
    memory.first_frame += window_frames;
    perception::FrontEndTimings t;
    auto tensor = perception::window_to_tensor(window(), detector, embedder, config, &t, carried);
    benchmark::DoNotOptimize(tensor.ok());
    sum.selection_ms += t.selection_ms, sum.detection_ms += t.detection_ms,
        sum.tensor_ms += t.tensor_ms;
    ++n;
  }
  state.counters["selection_ms"] = sum.selection_ms / n;
  state.counters["detection_ms"] = sum.detection_ms / n;
  state.counters["tensor_ms"] = sum.tensor_ms / n;
}

void BM_FrontEndRange(benchmark::State& state) {
  auto detector = perception::make_range_detector(std::string(DIGFLEET_SOURCE_DIR) +
                                                  "/models/range-detector.yml");
  if (!detector) {
    state.SkipWithError(detector.error().message.c_str());
    return;
  }
  run(state, **detector);
}
BENCHMARK(BM_FrontEndRange)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// K-means alone (select_representative_frames) over the bench window's 84 frame features, as a
// stream runs it for every tensor (the features come from thumbnails kept along the stream). The
// argument: the time weight (16 for the shipped models).
void BM_FrameSelectionKMeans(benchmark::State& state) {
  use_one_core();
  const auto features = perception::AppearanceMotionEmbedder().embed(window());
  perception::FrameSelectionConfig config;
  config.time_weight = static_cast<double>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(perception::select_representative_frames(features, config).ok());
}
BENCHMARK(BM_FrameSelectionKMeans)
    ->Arg(1)
    ->Arg(16)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(200)
    ->UseRealTime();

// The shipped cnn detector, or nothing after marking the benchmark skipped with the reason. With
// three_scales, a whole frame is searched as before 2026-12-22: at 1, 0.5 and 0.25, unfused.
std::unique_ptr<perception::PersonDetector> shipped_cnn_detector(benchmark::State& state,
                                                                 bool mirror = false,
                                                                 bool three_scales = false) {
  perception::CnnDetectorOptions options;
  options.mirror = mirror;
  if (three_scales) {
    options.scales = {1.0, 0.5, 0.25};
    options.scale_fusion_iou = 0;
  }
  auto detector = perception::make_cnn_detector(DIGFLEET_SHIPPED_CNN_DETECTOR, options);
  if (!detector) {
    state.SkipWithError(detector.error().message.c_str());
    return nullptr;
  }
  return std::move(*detector);
}

// A cold window (nobody tracked yet), by the candidate tracks it starts (the argument).
void BM_FrontEndCnn(benchmark::State& state) {
  auto detector = shipped_cnn_detector(state);
  if (!detector) return;
  run(state, *detector, false, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_FrontEndCnn)
    ->Arg(1)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

void BM_FrontEndCnnTracked(benchmark::State& state) {
  auto detector = shipped_cnn_detector(state);
  if (!detector) return;
  run(state, *detector, true);
}
BENCHMARK(BM_FrontEndCnnTracked)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// One region search of the cnn detector around the person of the bench window's first frame, as
// the front end cuts it for a tracked person (tracked_search_region). The counters give the
// region's size. The argument: 1 searches the mirror image too (--cnn-mirror).
void BM_CnnRegionSearch(benchmark::State& state) {
  auto detector = shipped_cnn_detector(state, state.range(0) == 1);
  if (!detector) return;
  use_one_core();
  const cv::Mat& frame = window().front();
  const auto found = detector->detect(frame);
  if (!found || found->empty()) {
    state.SkipWithError("nobody found in the bench window's first frame");
    return;
  }
  const cv::Rect2d region = perception::tracked_search_region(found->front().box);
  for (auto _ : state) benchmark::DoNotOptimize(detector->detect_in(frame, region).ok());
  state.counters["region_width_px"] = region.width;
  state.counters["region_height_px"] = region.height;
}
BENCHMARK(BM_CnnRegionSearch)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50)
    ->UseRealTime();

// One whole-frame search of the cnn detector (640x480 at scales 1, 0.5 and 0.25); the argument
// as above.
void BM_CnnWholeFrame(benchmark::State& state) {
  auto detector = shipped_cnn_detector(state, state.range(0) == 1);
  if (!detector) return;
  use_one_core();
  const cv::Mat& frame = window().front();
  for (auto _ : state) benchmark::DoNotOptimize(detector->detect(frame).ok());
}
BENCHMARK(BM_CnnWholeFrame)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->UseRealTime();

// Counts the searches it passes on to a detector.
class CountingDetector final : public perception::PersonDetector {
 public:
  explicit CountingDetector(std::unique_ptr<perception::PersonDetector> inner)
      : inner_(std::move(inner)) {}
  Result<std::vector<perception::Detection>> detect(const cv::Mat& bgr) override {
    ++whole_frame_searches;
    return inner_->detect(bgr);
  }
  Result<std::vector<perception::Detection>> detect_in(const cv::Mat& bgr,
                                                       const cv::Rect2d& region) override {
    ++region_searches;
    return inner_->detect_in(bgr, region);
  }
  std::string name() const override { return inner_->name(); }
  int whole_frame_searches = 0;
  int region_searches = 0;

 private:
  std::unique_ptr<perception::PersonDetector> inner_;
};

// The streaming front end as a live camera drives it: frames pushed one at a time (the 84-frame
// clip looped), a tensor every 4 frames; the time per tensor includes the 4 frames' copies and
// thumbnails. The window's frame features come from thumbnails kept along the stream, and a
// representative frame that an earlier window searched is not searched again (WindowMemory).
void BM_StreamingFrontEndCnn(benchmark::State& state) {
  auto detector = shipped_cnn_detector(state, state.range(1) == 1, state.range(3) == 3);
  if (!detector) return;
  use_one_core();
  auto counting = std::make_shared<CountingDetector>(std::move(detector));
  perception::StreamingConfig config;
  config.crop_reuse_tolerance_px = static_cast<double>(state.range(0)) / 100.0;
  config.front_end.tensor.flow_preset = static_cast<perception::FlowPreset>(state.range(2));
  perception::StreamingFrontEnd stream(counting, config);
  const auto& frames = window();
  std::size_t next = 0;
  auto push_until_a_tensor = [&] {
    while (true) {
      const cv::Mat& frame = frames[next % frames.size()];
      ++next;
      if (auto out = stream.push(frame, static_cast<double>(next) / 21.0)) return out->tensor.ok();
    }
  };
  push_until_a_tensor();  // the first window: full, and its whole-frame search
  counting->whole_frame_searches = counting->region_searches = 0;
  const long reused_before = stream.memory().crops.reused,
             computed_before = stream.memory().crops.computed;
  int found = 0;
  for (auto _ : state) found += push_until_a_tensor() ? 1 : 0;
  const double tensors = static_cast<double>(state.iterations());
  state.counters["person_found"] = found / tensors;
  state.counters["whole_frame_searches"] = counting->whole_frame_searches / tensors;
  state.counters["region_searches"] = counting->region_searches / tensors;
  const auto& crops = stream.memory().crops;
  const double reused = static_cast<double>(crops.reused - reused_before),
               computed = static_cast<double>(crops.computed - computed_before);
  state.counters["crops_reused"] = reused / (reused + computed);
}
// The arguments: the crop reuse tolerance in hundredths of a crop pixel (0: exact tensors), 1 to
// search the mirror images too (--cnn-mirror), the flow's DIS preset (2 medium, the default;
// 1 fast; 0 ultrafast), and the scales a whole frame is searched at (4: 2 to 0.25, fused, the
// default; 3: 1 to 0.25, unfused).
constexpr long kMedium = static_cast<long>(perception::FlowPreset::kMedium),
               kFast = static_cast<long>(perception::FlowPreset::kFast),
               kUltrafast = static_cast<long>(perception::FlowPreset::kUltrafast);
BENCHMARK(BM_StreamingFrontEndCnn)
    ->Args({0, 0, kMedium, 4})
    ->Args({25, 0, kMedium, 4})
    ->Args({50, 0, kMedium, 4})
    ->Args({100, 0, kMedium, 4})
    ->Args({50, 1, kMedium, 4})
    ->Args({50, 0, kFast, 4})
    ->Args({50, 0, kUltrafast, 4})
    ->Args({50, 0, kMedium, 3})
    ->Args({50, 0, kUltrafast, 3})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->UseRealTime();

// The camera's motion measured for one frame as a stream measures it (against the frame before;
// camera_motion.hpp), on one core, at the shipped measurement scale and at full size.
void BM_SceneShift(benchmark::State& state) {
  use_one_core();
  perception::CameraMotionConfig config;
  config.scale = static_cast<double>(state.range(0)) / 100.0;
  const cv::Mat from = perception::camera_motion_image(window()[10], config);
  for (auto _ : state) {
    const cv::Mat to = perception::camera_motion_image(window()[11], config);
    benchmark::DoNotOptimize(perception::scene_shift(from, to, config));
  }
}
BENCHMARK(BM_SceneShift)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrontEndHog(benchmark::State& state) {
  auto detector = perception::make_hog_detector();
  run(state, *detector);
}
BENCHMARK(BM_FrontEndHog)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_FrontEndDarknetTiled(benchmark::State& state) {
  perception::DnnDetectorOptions options;
  options.model = std::string(DIGFLEET_SHARED_DIR) +
                  "/models/yolo-fastest-1.1_body/yolo-fastest-1.1_body.weights";
  options.config =
      std::string(DIGFLEET_SHARED_DIR) + "/models/yolo-fastest-1.1_body/yolo-fastest-1.1_body.cfg";
  auto detector = perception::make_dnn_detector(options);
  if (!detector) {
    state.SkipWithError(detector.error().message.c_str());
    return;
  }
  run(state, **detector);
}
BENCHMARK(BM_FrontEndDarknetTiled)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
