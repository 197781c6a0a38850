#include "digfleet/perception/range_detector.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "detector/hog_pyramid.hpp"
#include "digfleet/core/rng.hpp"
#include "digfleet/perception/video_source.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
using Model = RangeDetectorModel;

cv::HOGDescriptor make_hog() {
  return cv::HOGDescriptor({Model::kWindowWidth, Model::kWindowHeight}, {8, 8}, {4, 4}, {4, 4}, 9);
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// The detector window for a person box: margin x taller, the window's aspect, same centre.
cv::Rect2d window_for(const cv::Rect2d& box, double margin) {
  const double h = box.height * margin;
  const double w = h * Model::kWindowWidth / Model::kWindowHeight;
  return {box.x + box.width / 2 - w / 2, box.y + box.height / 2 - h / 2, w, h};
}

// A grey frame with a replicated border wide enough for any window that overlaps the image, so
// window crops never pad again.
struct PaddedGrey {
  cv::Mat image;
  int pad = 0;
  cv::Mat source;  // the unpadded frame, for enlarging windows
  explicit PaddedGrey(const cv::Mat& grey) : pad(std::max(grey.cols, grey.rows)), source(grey) {
    cv::copyMakeBorder(grey, image, pad, pad, pad, pad, cv::BORDER_REPLICATE);
  }
};

// HOG features of an arbitrary window of the image (border replicated outside it).
std::vector<float> window_features(const cv::HOGDescriptor& hog, const PaddedGrey& grey,
                                   const cv::Rect2d& window) {
  const double sx = Model::kWindowWidth / window.width, sy = Model::kWindowHeight / window.height;
  cv::Mat patch;
  if (sx < 1.0 && window.width > 2 * Model::kWindowWidth) {
    // Area-average when shrinking a lot: crop at native size from the padded frame, then resize.
    cv::Rect r(static_cast<int>(std::round(window.x)) + grey.pad,
               static_cast<int>(std::round(window.y)) + grey.pad,
               std::max(1, static_cast<int>(std::round(window.width))),
               std::max(1, static_cast<int>(std::round(window.height))));
    r &= cv::Rect(0, 0, grey.image.cols, grey.image.rows);
    cv::resize(grey.image(r), patch, {Model::kWindowWidth, Model::kWindowHeight}, 0, 0,
               cv::INTER_AREA);
  } else {
    const cv::Matx23d m(sx, 0, -window.x * sx, 0, sy, -window.y * sy);
    cv::warpAffine(grey.source, patch, m, {Model::kWindowWidth, Model::kWindowHeight},
                   cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  std::vector<float> features;
  hog.compute(patch, features);
  return features;
}

cv::Rect2d apply_regression(const Model& model, const std::vector<float>& f,
                            const cv::Rect2d& window) {
  if (model.box_regression.empty()) {
    const double h = window.height / model.window_margin;
    return {window.x + window.width / 2 - 0.2 * h, window.y + window.height / 2 - h / 2, 0.4 * h,
            h};
  }
  double out[4] = {0, 0, 0, 0};
  const int d = static_cast<int>(f.size());
  for (int k = 0; k < 4; ++k) {
    double s = model.box_regression.at<double>(d, k);
    for (int i = 0; i < d; ++i)
      s += f[static_cast<std::size_t>(i)] * model.box_regression.at<double>(i, k);
    out[k] = s;
  }
  const double cx = window.x + window.width / 2 + out[0] * window.width;
  const double cy = window.y + window.height / 2 + out[1] * window.height;
  const double w = window.width * std::exp(std::clamp(out[2], -2.0, 2.0));
  const double h = window.height * std::exp(std::clamp(out[3], -2.0, 2.0));
  return {cx - w / 2, cy - h / 2, w, h};
}

double rescore(const Model& model, const std::vector<float>& f) {
  if (model.rescorer_hidden.empty()) return 0.0;
  const int hidden = model.rescorer_hidden.rows, d = static_cast<int>(f.size());
  double out = model.rescorer_output.at<float>(0, hidden);
  for (int h = 0; h < hidden; ++h) {
    const float* w = model.rescorer_hidden.ptr<float>(h);
    double a = w[d];
    for (int i = 0; i < d; ++i) a += w[i] * f[static_cast<std::size_t>(i)];
    if (a > 0) out += model.rescorer_output.at<float>(0, h) * a;
  }
  return out;
}

class RangeDetector final : public PersonDetector {
 public:
  RangeDetector(Model model, RangeDetectorOptions options)
      : model_(std::move(model)), options_(options), hog_(make_hog()) {
    hog_.setSVMDetector(model_.weights);
  }

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3) return Error{"range: expected a BGR frame"};
    cv::Mat grey, scaled;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, scaled, {}, options_.upscale, options_.upscale, cv::INTER_LINEAR);
    // OpenCV's HOG scan reads past an image smaller than its window (it crashed on a 2 m
    // person's clipped region): nobody fits in such an image anyway.
    if (scaled.cols < hog_.winSize.width || scaled.rows < hog_.winSize.height) {
      return std::vector<Detection>{};
    }
    std::vector<cv::Rect> found;
    std::vector<double> margins;
    const double hit = std::log(options_.candidate_score / (1 - options_.candidate_score));
    detector::scan_hog_pyramid(hog_, scaled, {hit, {4, 4}, {0, 0}, options_.scale_step}, found,
                               margins);
    std::vector<Detection> windows;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const cv::Rect2d w(found[i].x / options_.upscale, found[i].y / options_.upscale,
                         found[i].width / options_.upscale, found[i].height / options_.upscale);
      windows.push_back({w, sigmoid(i < margins.size() ? margins[i] : 0.0)});
    }
    // Raw windows can number thousands: keep the strongest before the quadratic suppression.
    const std::size_t keep = static_cast<std::size_t>(options_.max_candidates) * 8;
    if (windows.size() > keep) {
      sort_detections(windows);  // deterministic: the parallel scan's order depends on threads
      windows.resize(keep);
    }
    windows = non_maximum_suppression(std::move(windows), 0.5);
    if (static_cast<int>(windows.size()) > options_.max_candidates)
      windows.resize(static_cast<std::size_t>(options_.max_candidates));
    std::vector<Detection> out;
    const cv::Rect2d image(0, 0, bgr.cols, bgr.rows);
    const PaddedGrey padded(grey);
    for (const auto& w : windows) {
      const std::vector<float> f = window_features(hog_, padded, w.box);
      const double score = model_.rescorer_hidden.empty() ? w.score : sigmoid(rescore(model_, f));
      if (score < options_.min_score) continue;
      const cv::Rect2d box = apply_regression(model_, f, w.box) & image;
      if (box.area() > 0) out.push_back({box, score});
    }
    out = non_maximum_suppression(std::move(out), options_.nms_iou);
    if (static_cast<int>(out.size()) > options_.max_detections)
      out.resize(static_cast<std::size_t>(options_.max_detections));
    return out;
  }
  std::string name() const override { return "range"; }

 private:
  Model model_;
  RangeDetectorOptions options_;
  cv::HOGDescriptor hog_;
};

struct Sample {
  std::vector<float> features;
  int label;                       // +1 person, -1 background
  std::array<double, 4> target{};  // positives: the box relative to the window
};

// Weight of a positive sample that balances the classes: negatives / positives.
double positive_weight(const std::vector<Sample>& samples) {
  long positives = 0;
  for (const auto& s : samples) positives += s.label > 0 ? 1 : 0;
  return static_cast<double>(samples.size() - positives) / std::max(1L, positives);
}

// Fisher-Yates with the project's deterministic RNG.
void shuffle(std::vector<std::size_t>& order, Rng& rng) {
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1],
              order[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(i) - 1))]);
  }
}

// Logistic regression by SGD with L2, positives weighted to balance the classes. Deterministic.
std::vector<float> train_linear(const std::vector<Sample>& samples, int epochs, double lambda,
                                std::uint64_t seed) {
  const std::size_t d = samples.front().features.size();
  std::vector<double> w(d + 1, 0.0);
  const double pos_weight = positive_weight(samples);
  std::vector<std::size_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  Rng rng(seed);
  long t = 0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    shuffle(order, rng);
    for (std::size_t k : order) {
      const Sample& s = samples[k];
      double margin = w[d];
      for (std::size_t j = 0; j < d; ++j) margin += w[j] * s.features[j];
      const double y = s.label;
      const double grad = -y * sigmoid(-y * margin) * (s.label > 0 ? pos_weight : 1.0);
      const double lr = 0.5 / std::sqrt(1.0 + static_cast<double>(++t) / 1000.0);
      for (std::size_t j = 0; j < d; ++j) w[j] -= lr * (grad * s.features[j] + lambda * w[j]);
      w[d] -= lr * grad;
    }
  }
  return {w.begin(), w.end()};
}

// A one-hidden-layer network (ReLU, logistic output) by SGD; positives weighted to balance.
void train_rescorer(const std::vector<Sample>& samples, int hidden, int epochs, std::uint64_t seed,
                    cv::Mat& w1, cv::Mat& w2) {
  const int d = static_cast<int>(samples.front().features.size());
  Rng rng(seed);
  w1.create(hidden, d + 1, CV_32F);
  w2.create(1, hidden + 1, CV_32F);
  const double scale1 = std::sqrt(2.0 / d);
  for (int h = 0; h < hidden; ++h) {
    for (int i = 0; i <= d; ++i)
      w1.at<float>(h, i) = i == d ? 0.f : static_cast<float>(rng.normal() * scale1);
  }
  for (int h = 0; h <= hidden; ++h)
    w2.at<float>(0, h) =
        h == hidden ? 0.f : static_cast<float>(rng.normal() * std::sqrt(1.0 / hidden));
  const double pos_weight = positive_weight(samples);
  std::vector<std::size_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<double> a(static_cast<std::size_t>(hidden));
  for (int epoch = 0; epoch < epochs; ++epoch) {
    const double lr = 0.05 / (1.0 + epoch * 0.3);
    shuffle(order, rng);
    for (std::size_t k : order) {
      const Sample& s = samples[k];
      double out = w2.at<float>(0, hidden);
      for (int h = 0; h < hidden; ++h) {
        const float* w = w1.ptr<float>(h);
        double z = w[d];
        for (int i = 0; i < d; ++i) z += w[i] * s.features[static_cast<std::size_t>(i)];
        a[static_cast<std::size_t>(h)] = z > 0 ? z : 0;
        out += w2.at<float>(0, h) * a[static_cast<std::size_t>(h)];
      }
      const double y = s.label > 0 ? 1.0 : 0.0;
      const double g = (sigmoid(out) - y) * (s.label > 0 ? pos_weight : 1.0);
      for (int h = 0; h < hidden; ++h) {
        if (a[static_cast<std::size_t>(h)] > 0) {
          const double gh = g * w2.at<float>(0, h);
          float* w = w1.ptr<float>(h);
          for (int i = 0; i < d; ++i)
            w[i] -= static_cast<float>(lr * gh * s.features[static_cast<std::size_t>(i)]);
          w[d] -= static_cast<float>(lr * gh);
        }
        w2.at<float>(0, h) -= static_cast<float>(
            lr * (g * a[static_cast<std::size_t>(h)] + 1e-4 * w2.at<float>(0, h)));
      }
      w2.at<float>(0, hidden) -= static_cast<float>(lr * g);
    }
  }
}

cv::Mat train_regression(const std::vector<Sample>& samples, double alpha) {
  std::vector<const Sample*> pos;
  for (const auto& s : samples) {
    if (s.label > 0) pos.push_back(&s);
  }
  const int d = static_cast<int>(samples.front().features.size()) + 1;
  cv::Mat xtx = cv::Mat::zeros(d, d, CV_64F), xty = cv::Mat::zeros(d, 4, CV_64F);
  std::vector<double> x(static_cast<std::size_t>(d));
  for (const Sample* s : pos) {
    for (int i = 0; i < d - 1; ++i)
      x[static_cast<std::size_t>(i)] = s->features[static_cast<std::size_t>(i)];
    x[static_cast<std::size_t>(d - 1)] = 1.0;
    for (int i = 0; i < d; ++i) {
      double* row = xtx.ptr<double>(i);
      for (int j = 0; j < d; ++j)
        row[j] += x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(j)];
      for (int k = 0; k < 4; ++k)
        xty.at<double>(i, k) +=
            x[static_cast<std::size_t>(i)] * s->target[static_cast<std::size_t>(k)];
    }
  }
  for (int i = 0; i < d - 1; ++i) xtx.at<double>(i, i) += alpha;
  cv::Mat theta;
  cv::solve(xtx, xty, theta, cv::DECOMP_CHOLESKY);
  return theta;
}

}  // namespace

Status RangeDetectorModel::save(const fs::path& file) const {
  cv::FileStorage fs_out(file.string(), cv::FileStorage::WRITE);
  if (!fs_out.isOpened()) return Error{file.string() + ": cannot write the detector model"};
  fs_out << "kind"
         << "digfleet-range-detector"
         << "version" << 1;
  fs_out << "window_width" << kWindowWidth << "window_height" << kWindowHeight << "window_margin"
         << window_margin;
  fs_out << "weights" << cv::Mat(weights).t();
  fs_out << "box_regression" << box_regression;
  fs_out << "rescorer_hidden" << rescorer_hidden << "rescorer_output" << rescorer_output;
  fs_out << "training_positives" << training_positives << "training_negatives"
         << training_negatives;
  return Status::success();
}

Result<RangeDetectorModel> RangeDetectorModel::load(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return Error{file.string() + ": detector model file not found"};
  try {
    cv::FileStorage in(file.string(), cv::FileStorage::READ);
    if (!in.isOpened() || static_cast<std::string>(in["kind"]) != "digfleet-range-detector") {
      return Error{file.string() + ": not a DiG-Fleet range detector model"};
    }
    if (static_cast<int>(in["window_width"]) != kWindowWidth ||
        static_cast<int>(in["window_height"]) != kWindowHeight) {
      return Error{file.string() + ": window size differs from this build's 12x32"};
    }
    RangeDetectorModel m;
    cv::Mat w;
    in["weights"] >> w;
    in["box_regression"] >> m.box_regression;
    in["rescorer_hidden"] >> m.rescorer_hidden;
    in["rescorer_output"] >> m.rescorer_output;
    if (!m.rescorer_hidden.empty() &&
        (m.rescorer_hidden.cols != static_cast<int>(make_hog().getDescriptorSize()) + 1 ||
         m.rescorer_output.cols != m.rescorer_hidden.rows + 1 ||
         m.rescorer_hidden.type() != CV_32F)) {
      return Error{file.string() + ": rescorer has the wrong size"};
    }
    m.window_margin = static_cast<double>(in["window_margin"]);
    m.training_positives = static_cast<int>(in["training_positives"]);
    m.training_negatives = static_cast<int>(in["training_negatives"]);
    const auto descriptor = make_hog().getDescriptorSize();
    if (w.total() != descriptor + 1 || w.type() != CV_32F)
      return Error{file.string() + ": weights have the wrong size"};
    if (!m.box_regression.empty() &&
        (m.box_regression.rows != static_cast<int>(descriptor) + 1 || m.box_regression.cols != 4)) {
      return Error{file.string() + ": box_regression has the wrong size"};
    }
    m.weights.assign(w.begin<float>(), w.end<float>());
    return m;
  } catch (const cv::Exception& e) {
    return Error{file.string() + ": cannot read the detector model: " + e.msg};
  }
}

Result<std::unique_ptr<PersonDetector>> make_range_detector(const fs::path& model_file,
                                                            RangeDetectorOptions options) {
  auto model = RangeDetectorModel::load(model_file);
  if (!model) return model.error();
  return make_range_detector(std::move(model).value(), options);
}

std::unique_ptr<PersonDetector> make_range_detector(RangeDetectorModel model,
                                                    RangeDetectorOptions options) {
  return std::make_unique<RangeDetector>(std::move(model), options);
}

Result<RangeDetectorModel> train_range_detector(const RangeTrainingOptions& o,
                                                const TrainingLog& log) {
  if (o.datasets.empty()) return Error{"train-detector: no --data folder"};
  const cv::HOGDescriptor hog = make_hog();
  Rng rng(o.seed);
  std::vector<Sample> samples;
  struct HardFrame {
    cv::Mat grey;
    cv::Rect2d truth;
  };
  std::vector<HardFrame> hard_frames;
  const double margin = 1.15;
  for (const auto& dir : o.datasets) {
    std::ifstream manifest(dir / "manifest.jsonl");
    if (!manifest) return Error{"--data " + dir.string() + ": no manifest.jsonl"};
    std::string line;
    while (std::getline(manifest, line)) {
      if (line.empty()) continue;
      const auto entry = nlohmann::json::parse(line, nullptr, false);
      if (entry.is_discarded() || !entry.contains("video") || !entry.contains("boxes")) {
        return Error{(dir / "manifest.jsonl").string() + ": malformed line"};
      }
      auto source = open_video_file(dir / entry["video"].get<std::string>());
      if (!source) return source.error();
      auto frames = read_all(**source);
      if (!frames) return frames.error();
      const auto& boxes = entry["boxes"];
      const auto& clipped = entry.value("box_clipped", nlohmann::json::array());
      const int n = static_cast<int>(frames->size());
      for (int j = 0; j < o.frames_per_clip; ++j) {
        const int i = std::min(n - 1, static_cast<int>((j + 0.5) * n / o.frames_per_clip));
        if (i >= static_cast<int>(boxes.size()) || boxes[i].is_null()) continue;
        const cv::Rect2d truth(boxes[i][0].get<double>(), boxes[i][1].get<double>(),
                               boxes[i][2].get<double>(), boxes[i][3].get<double>());
        const bool cut = i < static_cast<int>(clipped.size()) && clipped[i].get<bool>();
        cv::Mat grey_frame;
        cv::cvtColor((*frames)[static_cast<std::size_t>(i)].image, grey_frame, cv::COLOR_BGR2GRAY);
        const PaddedGrey grey(grey_frame);
        if (!cut && truth.height >= 8) {
          const cv::Rect2d aligned = window_for(truth, margin);
          for (int k = 0; k <= o.jittered_positives; ++k) {
            cv::Rect2d w = aligned;
            if (k > 0) {
              const double s = std::exp(rng.uniform(-0.12, 0.12));
              w = cv::Rect2d(
                  aligned.x + rng.uniform(-0.1, 0.1) * aligned.width + aligned.width * (1 - s) / 2,
                  aligned.y + rng.uniform(-0.06, 0.06) * aligned.height +
                      aligned.height * (1 - s) / 2,
                  aligned.width * s, aligned.height * s);
            }
            Sample pos{window_features(hog, grey, w), 1, {}};
            pos.target = {(truth.x + truth.width / 2 - (w.x + w.width / 2)) / w.width,
                          (truth.y + truth.height / 2 - (w.y + w.height / 2)) / w.height,
                          std::log(truth.width / w.width), std::log(truth.height / w.height)};
            samples.push_back(std::move(pos));
            // The mirror image is a person too (left and right arms swap).
            cv::Mat flipped_frame;
            cv::flip(grey_frame, flipped_frame, 1);
            const PaddedGrey flipped(flipped_frame);
            const cv::Rect2d wf(grey_frame.cols - w.x - w.width, w.y, w.width, w.height);
            Sample mirrored{window_features(hog, flipped, wf), 1, {}};
            mirrored.target = {-(truth.x + truth.width / 2 - (w.x + w.width / 2)) / w.width,
                               samples.back().target[1], samples.back().target[2],
                               samples.back().target[3]};
            samples.push_back(std::move(mirrored));
          }
        }
        // Background: random windows, and near misses around the person (shifted, too big, too
        // small).
        const cv::Rect2d aligned = window_for(truth, margin);
        for (int k = 0; k < o.negatives_per_frame + 3; ++k) {
          cv::Rect2d w;
          if (k < 3) {
            const double s = k == 0 ? 2.2 : (k == 1 ? 0.45 : 1.0);
            const double shift =
                k == 2 ? (rng.bernoulli(0.5) ? 1.0 : -1.0) * 0.9 * aligned.width : 0.0;
            w = cv::Rect2d(aligned.x + shift + aligned.width * (1 - s) / 2,
                           aligned.y + aligned.height * (1 - s) / 2, aligned.width * s,
                           aligned.height * s);
          } else {
            const double h = std::exp(rng.uniform(std::log(20.0), std::log(550.0)));
            const double wd = h * Model::kWindowWidth / Model::kWindowHeight;
            w = cv::Rect2d(rng.uniform(-wd / 4, grey_frame.cols - wd * 0.75),
                           rng.uniform(-h / 4, grey_frame.rows - h * 0.75), wd, h);
          }
          if (iou(w, aligned) > 0.3) continue;
          samples.push_back({window_features(hog, grey, w), -1, {}});
        }
        if (static_cast<int>(hard_frames.size()) < o.hard_negative_frames && rng.bernoulli(0.5)) {
          hard_frames.push_back({grey_frame, truth});
        }
      }
    }
  }
  long positives = 0;
  for (const auto& s : samples) positives += s.label > 0;
  if (positives < 10) return Error{"train-detector: fewer than 10 person boxes in the data"};
  if (log)
    log("samples: " + std::to_string(positives) + " person windows, " +
        std::to_string(samples.size() - positives) + " background");
  Model model;
  model.window_margin = margin;
  model.weights = train_linear(samples, o.epochs, o.regularization, o.seed);
  model.box_regression = train_regression(samples, 1e-2);
  // Hard negatives: what the current linear stage fires on away from the person.
  auto mine = [&](const RangeDetectorOptions& mining) {
    auto detector = make_range_detector(model, mining);
    long added = 0;
    for (const auto& frame : hard_frames) {
      cv::Mat bgr;
      cv::cvtColor(frame.grey, bgr, cv::COLOR_GRAY2BGR);
      auto detections = detector->detect(bgr);
      if (!detections) continue;
      for (const auto& d : *detections) {
        if (iou(d.box, frame.truth) > 0.2) continue;
        samples.push_back(
            {window_features(hog, PaddedGrey(frame.grey), window_for(d.box, margin)), -1, {}});
        ++added;
      }
    }
    return added;
  };
  RangeDetectorOptions strong;  // round 1: confident mistakes
  strong.candidate_score = 0.5;
  strong.min_score = 0.5;
  strong.max_detections = 30;
  strong.nms_iou = 0.5;
  const long hard = mine(strong);
  if (log) log("hard negatives: " + std::to_string(hard));
  model.weights = train_linear(samples, o.epochs, o.regularization, o.seed + 1);
  // Round 2, at the candidate threshold: the re-scorer learns to tell the person from what the
  // retrained linear stage still confuses with one.
  RangeDetectorOptions candidates;
  candidates.candidate_score = 0.3;
  candidates.min_score = 0.0;
  candidates.max_detections = 40;
  const long confusers = mine(candidates);
  if (log) log("second-stage negatives: " + std::to_string(confusers));
  train_rescorer(samples, o.rescorer_hidden, o.rescorer_epochs, o.seed + 2, model.rescorer_hidden,
                 model.rescorer_output);
  model.training_positives = static_cast<int>(positives);
  model.training_negatives = static_cast<int>(samples.size() - positives);
  return model;
}

}  // namespace digfleet::perception
