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
#include "detector/training_samples.hpp"
#include "digfleet/core/rng.hpp"
#include "digfleet/perception/cnn_detector.hpp"
#include "digfleet/perception/video_source.hpp"
#include "model/schedule.hpp"
#include "model/tagged_archive.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
using detector::TrainingFrame;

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

double learning_rate_at(const CnnTrainingOptions& o, int step) {
  return model::warmup_cosine(o.learning_rate, o.min_learning_rate, o.warmup_steps, step, o.steps);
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
  if (!(o.hard_negative_rate >= 0 && o.hard_negative_rate <= 1)) {
    return Error{"train-detector: the share of crops on hard negatives must be in [0, 1]"};
  }
  if (o.hard_negative_rate > 0 && o.init.empty()) {
    return Error{"train-detector: hard negatives are mined with the --init model; give one"};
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
    std::vector<detector::Confuser> confusers;
    if (o.hard_negative_rate > 0) {
      auto searcher = make_cnn_detector(o.init);
      if (!searcher) return Error{"--init " + searcher.error().message};
      const auto progress = [&](std::size_t searched, std::size_t found) {
        if (log && (searched % 1000 == 0 || searched == frames->size())) {
          log("searched " + std::to_string(searched) + "/" + std::to_string(frames->size()) +
              " frames for hard negatives: " + std::to_string(found));
        }
      };
      auto mined = detector::mine_hard_negatives(*frames, **searcher, o.hard_negative_min_score,
                                                 o.hard_negative_max_iou, progress);
      if (!mined) return Error{"train-detector: " + mined.error().message};
      confusers = std::move(mined).value();
      report.hard_negatives = static_cast<int>(confusers.size());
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
        std::optional<cv::Rect2d> confuser;
        std::size_t index = 0;
        if (o.hard_negative_rate > 0 && !confusers.empty() && rng.bernoulli(o.hard_negative_rate)) {
          const detector::Confuser& picked = confusers[static_cast<std::size_t>(
              rng.uniform_int(0, static_cast<int>(confusers.size()) - 1))];
          index = picked.frame;
          confuser = picked.box;
        } else {
          index =
              static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(frames->size()) - 1));
        }
        const TrainingFrame sample =
            detector::training_crop((*frames)[index], o.crop_px, o.upscale_small, confuser, rng);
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
