// Training the CNN person detector on generated frames and their ground-truth boxes.

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <thread>

#include "detector/center_net.hpp"
#include "digfleet/core/rng.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/video_source.hpp"
#include "model/tagged_archive.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;

struct TrainingFrame {
  cv::Mat bgr;
  std::vector<cv::Rect2d> people;  // empty when the person is out of view
};

struct ClipEntry {
  fs::path video;
  nlohmann::json boxes;
};

Result<std::vector<ClipEntry>> read_manifests(const std::vector<fs::path>& datasets) {
  std::vector<ClipEntry> clips;
  for (const auto& dir : datasets) {
    const fs::path manifest_path = dir / "manifest.jsonl";
    std::ifstream manifest(manifest_path);
    if (!manifest) return Error{"--data " + dir.string() + ": no manifest.jsonl"};
    std::string line;
    int line_number = 0;
    while (std::getline(manifest, line)) {
      ++line_number;
      if (line.empty()) continue;
      const auto entry = nlohmann::json::parse(line, nullptr, false);
      if (entry.is_discarded() || !entry.contains("video") || !entry["video"].is_string() ||
          !entry.contains("boxes") || !entry["boxes"].is_array()) {
        return Error{manifest_path.string() + ":" + std::to_string(line_number) +
                     ": needs the keys video and boxes"};
      }
      clips.push_back({dir / entry["video"].get<std::string>(), entry["boxes"]});
    }
  }
  if (clips.empty()) return Error{"train-detector: the --data folders hold no clips"};
  return clips;
}

// frames_per_clip frames spread evenly over one clip, decoded, with their boxes.
Result<std::vector<TrainingFrame>> clip_frames(const ClipEntry& clip, int frames_per_clip) {
  auto source = open_video_file(clip.video);
  if (!source) return source.error();
  auto frames = read_all(**source);
  if (!frames) return frames.error();
  const int n = static_cast<int>(frames->size());
  std::vector<TrainingFrame> out;
  for (int j = 0; j < frames_per_clip && n > 0; ++j) {
    const int i = std::min(n - 1, static_cast<int>((j + 0.5) * n / frames_per_clip));
    TrainingFrame frame{(*frames)[static_cast<std::size_t>(i)].image, {}};
    if (i < static_cast<int>(clip.boxes.size()) && clip.boxes[i].is_array() &&
        clip.boxes[i].size() == 4) {
      const auto& b = clip.boxes[i];
      frame.people.emplace_back(b[0].get<double>(), b[1].get<double>(), b[2].get<double>(),
                                b[3].get<double>());
    }
    out.push_back(std::move(frame));
  }
  return out;
}

// Every clip's frames, decoded on `threads` threads, in manifest order.
Result<std::vector<TrainingFrame>> load_frames(const std::vector<ClipEntry>& clips,
                                               int frames_per_clip, int threads) {
  std::vector<std::vector<TrainingFrame>> per_clip(clips.size());
  std::atomic<std::size_t> next{0};
  std::mutex failure_mutex;
  std::optional<Error> failure;
  auto worker = [&] {
    for (std::size_t i = next++; i < clips.size(); i = next++) {
      auto frames = clip_frames(clips[i], frames_per_clip);
      if (!frames) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = frames.error();
        return;
      }
      per_clip[i] = std::move(frames).value();
    }
  };
  std::vector<std::jthread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(worker);
  pool.clear();  // joins
  if (failure) return *failure;
  std::vector<TrainingFrame> all;
  for (auto& frames : per_clip) {
    for (auto& f : frames) all.push_back(std::move(f));
  }
  return all;
}

// One augmented training crop (crop x crop pixels) of a frame. Usually it holds the whole person:
// a person taller than 0.8 of the crop (closer than about 5 m) is shrunk to that, as a
// farther person would look; a quarter of the crops fall anywhere, and a person cut by their edge
// keeps the visible part as the box, as the generator boxes a person cut by the frame. Mirrored
// half the time, with brightness and contrast jittered. With probability `upscale_small`, a
// person under 0.4 of the crop tall is enlarged twice, resized as a search at scale 2 does.
TrainingFrame training_crop(const TrainingFrame& frame, int crop, double upscale_small, Rng& rng) {
  cv::Mat image = frame.bgr;
  std::vector<cv::Rect2d> people = frame.people;
  double scale = std::exp(rng.uniform(-0.1, 0.1));
  if (!people.empty()) scale = std::min(scale, 0.8 * crop / people.front().height);
  bool upscaled = false;
  if (upscale_small > 0 && !people.empty() && people.front().height < 0.4 * crop &&
      rng.bernoulli(upscale_small)) {
    scale *= 2;
    upscaled = true;
  }
  if (std::abs(scale - 1) > 1e-3) {
    cv::resize(frame.bgr, image, {}, scale, scale,
               scale < 1 || upscaled ? cv::INTER_AREA : cv::INTER_LINEAR);
    for (auto& b : people) b = {b.x * scale, b.y * scale, b.width * scale, b.height * scale};
  }
  if (image.cols < crop || image.rows < crop) {
    cv::copyMakeBorder(image, image, 0, std::max(0, crop - image.rows), 0,
                       std::max(0, crop - image.cols), cv::BORDER_REPLICATE);
  }
  const int max_x = image.cols - crop, max_y = image.rows - crop;
  int x0 = rng.uniform_int(0, max_x), y0 = rng.uniform_int(0, max_y);
  if (!people.empty() && rng.bernoulli(0.75)) {
    const cv::Rect2d& b = people.front();
    const int lo_x = std::clamp(static_cast<int>(std::ceil(b.x + b.width)) - crop, 0, max_x);
    const int hi_x = std::clamp(static_cast<int>(std::floor(b.x)), lo_x, max_x);
    const int lo_y = std::clamp(static_cast<int>(std::ceil(b.y + b.height)) - crop, 0, max_y);
    const int hi_y = std::clamp(static_cast<int>(std::floor(b.y)), lo_y, max_y);
    x0 = rng.uniform_int(lo_x, hi_x);
    y0 = rng.uniform_int(lo_y, hi_y);
  }
  TrainingFrame out;
  const double contrast = rng.uniform(0.75, 1.25), brightness = rng.uniform(-25.0, 25.0);
  image(cv::Rect(x0, y0, crop, crop))
      .convertTo(out.bgr, CV_8UC3, contrast, brightness + 127.5 * (1 - contrast));
  const cv::Rect2d window(x0, y0, crop, crop);
  for (const auto& b : people) {
    const cv::Rect2d visible = b & window;
    if (visible.area() < 0.5 * b.area()) continue;  // mostly outside: not this crop's person
    out.people.push_back(visible - cv::Point2d(x0, y0));
  }
  if (rng.bernoulli(0.5)) {
    cv::flip(out.bgr, out.bgr, 1);
    for (auto& b : out.people) b.x = crop - b.x - b.width;
  }
  return out;
}

double learning_rate_at(const CnnTrainingOptions& o, int step) {
  if (step < o.warmup_steps) return o.learning_rate * (step + 1) / o.warmup_steps;
  const double progress =
      static_cast<double>(step - o.warmup_steps) / std::max(1, o.steps - o.warmup_steps);
  return o.min_learning_rate + 0.5 * (o.learning_rate - o.min_learning_rate) *
                                   (1 + std::cos(3.141592653589793 * std::min(1.0, progress)));
}

}  // namespace

Result<CnnTrainingReport> train_cnn_detector(const CnnTrainingOptions& o,
                                             const CnnTrainingLog& log) {
  if (o.datasets.empty()) return Error{"train-detector: no --data folder"};
  if (o.out.empty()) return Error{"train-detector: no --out file"};
  if (o.steps < 1 || o.batch_size < 1 || o.frames_per_clip < 1) {
    return Error{"train-detector: steps, batch size and frames per clip must be positive"};
  }
  if (o.crop_px < detector::kInputMultiple || o.crop_px % detector::kInputMultiple != 0) {
    return Error{"train-detector: the crop must be a positive multiple of " +
                 std::to_string(detector::kInputMultiple) + " px"};
  }
  if (!(o.upscale_small >= 0 && o.upscale_small <= 1)) {
    return Error{"train-detector: the probability of enlarging a small person must be in [0, 1]"};
  }
  if (!(o.regression_min_heat > 0 && o.regression_min_heat <= 1)) {
    return Error{"train-detector: the regression's minimum heat must be in (0, 1]"};
  }
  auto checked = detector::config_from_json(detector::config_to_json(o.config), "--config");
  if (!checked) return checked.error();
  std::optional<detector::LoadedModel> base;  // the model to fine-tune, checked before any work
  if (!o.init.empty()) {
    auto loaded = detector::load_model(o.init);
    if (!loaded) return Error{"--init " + loaded.error().message};
    base = std::move(loaded).value();
  }
  const auto started = std::chrono::steady_clock::now();
  auto clips = read_manifests(o.datasets);
  if (!clips) return clips.error();
  auto frames = load_frames(*clips, o.frames_per_clip, o.threads);
  if (!frames) return frames.error();
  CnnTrainingReport report;
  for (const auto& frame : *frames) report.frames += frame.people.empty() ? 0 : 1;
  if (report.frames < 1) return Error{"train-detector: no person box in the data"};
  if (log) {
    log(std::to_string(frames->size()) + " frames from " + std::to_string(clips->size()) +
        " clips, " + std::to_string(report.frames) + " with a person box");
  }

  try {
    torch::manual_seed(o.seed);
    torch::set_num_threads(std::max(1, o.threads));
    CnnDetectorConfig config = o.config;
    detector::CenterNet net{nullptr};
    if (o.init.empty()) {
      net = detector::CenterNet(config);
    } else {
      config = base->config;
      net = base->net;
      if (log) log("starting from " + o.init.string());
    }
    net->train();
    for (const auto& p : net->parameters()) report.parameters += p.numel();
    torch::optim::AdamW optimizer(
        net->parameters(),
        torch::optim::AdamWOptions(o.learning_rate).weight_decay(o.weight_decay));
    Rng rng(derive_seed(o.seed, 0xDE7EC7ull));
    const int cells = o.crop_px / detector::kOutputStride;
    double window_loss = 0;
    for (int step = 0; step < o.steps; ++step) {
      std::vector<torch::Tensor> inputs, heats, regressions, masks, weights;
      for (int b = 0; b < o.batch_size; ++b) {
        const auto& frame = (*frames)[static_cast<std::size_t>(
            rng.uniform_int(0, static_cast<int>(frames->size()) - 1))];
        const TrainingFrame sample = training_crop(frame, o.crop_px, o.upscale_small, rng);
        inputs.push_back(detector::frame_to_input(sample.bgr));
        auto targets = detector::encode_targets(sample.people, cells, cells, o.regression_min_heat);
        heats.push_back(targets.heat);
        regressions.push_back(targets.regression);
        masks.push_back(targets.mask);
        weights.push_back(targets.regression_weight);
      }
      const double lr = learning_rate_at(o, step);
      for (auto& group : optimizer.param_groups()) {
        static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      }
      optimizer.zero_grad();
      const auto loss = detector::center_loss(net->forward(torch::cat(inputs)), torch::stack(heats),
                                              torch::stack(regressions), torch::stack(masks),
                                              torch::stack(weights));
      loss.backward();
      optimizer.step();
      const double value = loss.item<double>();
      if (!std::isfinite(value)) {
        return Error{"train-detector: the loss diverged at step " + std::to_string(step)};
      }
      window_loss += value;
      const int window = std::min(50, o.steps);
      if (step + 1 == window) report.first_loss = window_loss / window;
      if ((step + 1) % 50 == 0 || step + 1 == o.steps) {
        const int in_window = (step + 1) % 50 == 0 ? 50 : (step + 1) % 50;
        report.final_loss = window_loss / in_window;
        window_loss = 0;
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        if (log) {
          log("step " + std::to_string(step + 1) + "/" + std::to_string(o.steps) + "  loss " +
              std::to_string(report.final_loss) + "  lr " + std::to_string(lr) + "  " +
              std::to_string(static_cast<int>(seconds)) + " s");
        }
      }
      if ((step + 1) % 500 == 0 || step + 1 == o.steps) {
        net->eval();
        if (Status s = detector::save_model(net, config, o.out); !s) return s.error();
        net->train();
      }
    }
  } catch (const std::exception& e) {
    return Error{"train-detector: " + model::first_line(e.what())};
  }
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace digfleet::perception
