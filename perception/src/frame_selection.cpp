#include "digfleet/perception/frame_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "digfleet/core/rng.hpp"

namespace digfleet::perception {

cv::Mat AppearanceMotionEmbedder::thumbnail(const cv::Mat& bgr) {
  cv::Mat grey, small;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, {16, 12}, 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F, 1.0 / 255.0);
  return small;
}

std::vector<std::vector<float>> AppearanceMotionEmbedder::embed_thumbnails(
    const std::vector<cv::Mat>& thumbnails) {
  std::vector<std::vector<float>> out;
  out.reserve(thumbnails.size());
  const cv::Mat* previous = nullptr;
  for (const cv::Mat& small : thumbnails) {
    const cv::Mat motion =
        previous ? cv::Mat(cv::abs(small - *previous)) : cv::Mat::zeros(small.size(), CV_32F);
    previous = &small;
    std::vector<float> v(small.begin<float>(), small.end<float>());
    v.insert(v.end(), motion.begin<float>(), motion.end<float>());
    out.push_back(std::move(v));
  }
  // Standardize each dimension across the window.
  if (out.size() > 1) {
    const std::size_t dims = out.front().size();
    for (std::size_t d = 0; d < dims; ++d) {
      double mean = 0, var = 0;
      for (const auto& v : out) mean += v[d];
      mean /= static_cast<double>(out.size());
      for (const auto& v : out) var += (v[d] - mean) * (v[d] - mean);
      const double sd = std::sqrt(var / static_cast<double>(out.size()));
      for (auto& v : out) v[d] = sd > 1e-6 ? static_cast<float>((v[d] - mean) / sd) : 0.f;
    }
  }
  return out;
}

std::vector<std::vector<float>> AppearanceMotionEmbedder::embed(
    const std::vector<cv::Mat>& frames) const {
  std::vector<cv::Mat> thumbnails;
  thumbnails.reserve(frames.size());
  for (const cv::Mat& frame : frames) thumbnails.push_back(thumbnail(frame));
  return embed_thumbnails(thumbnails);
}

Result<std::vector<int>> select_representative_frames(
    const std::vector<std::vector<float>>& features, const FrameSelectionConfig& config) {
  const int n = static_cast<int>(features.size());
  const int r = config.frames;
  if (r < 1) return Error{"frame selection: frames (r) must be at least 1"};
  if (n < r) {
    return Error{"frame selection: the window has " + std::to_string(n) +
                 " frames, fewer than r = " + std::to_string(r)};
  }
  const std::size_t dims = features.front().size();
  for (const auto& f : features) {
    if (f.size() != dims) return Error{"frame selection: feature vectors differ in length"};
  }
  // Points: features plus the scaled time position, so clusters are also coherent in time.
  const double time_scale =
      config.time_weight * std::sqrt(static_cast<double>(std::max<std::size_t>(dims, 1)));
  std::vector<std::vector<double>> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    x[i].assign(features[i].begin(), features[i].end());
    x[i].push_back(time_scale * (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0));
  }
  auto dist2 = [](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
    return s;
  };
  // k-means++ initialization.
  Rng rng(config.seed);
  std::vector<std::vector<double>> centres;
  centres.push_back(x[static_cast<std::size_t>(rng.uniform_int(0, n - 1))]);
  std::vector<double> nearest(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres.size()) < r) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], dist2(x[i], centres.back()));
      total += nearest[i];
    }
    int pick = 0;
    if (total <= 0) {
      pick = static_cast<int>(centres.size());  // all points coincide: spread by index
    } else {
      double u = rng.uniform() * total;
      for (pick = 0; pick < n - 1 && u >= nearest[pick]; ++pick) u -= nearest[pick];
    }
    centres.push_back(x[static_cast<std::size_t>(pick)]);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int c = 0; c < r; ++c) {
        const double d = dist2(x[i], centres[c]);
        if (d < best_d) best_d = d, best = c;
      }
      if (label[i] != best) label[i] = best, changed = true;
    }
    // Recompute centres; an empty cluster takes the point farthest from its centre.
    std::vector<std::vector<double>> sums(static_cast<std::size_t>(r),
                                          std::vector<double>(x[0].size(), 0.0));
    std::vector<int> counts(static_cast<std::size_t>(r), 0);
    for (int i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < x[i].size(); ++k) sums[label[i]][k] += x[i][k];
      ++counts[label[i]];
    }
    for (int c = 0; c < r; ++c) {
      if (counts[c] == 0) {
        int far = 0;
        double far_d = -1;
        for (int i = 0; i < n; ++i) {
          const double d = dist2(x[i], centres[label[i]]);
          if (counts[label[i]] > 1 && d > far_d) far_d = d, far = i;
        }
        --counts[label[far]];
        label[far] = c;
        counts[c] = 1;
        centres[c] = x[far];
        changed = true;
        continue;
      }
      for (std::size_t k = 0; k < sums[c].size(); ++k) centres[c][k] = sums[c][k] / counts[c];
    }
    if (!changed) break;
  }
  // eq. 2: the member nearest each centroid; clusters are disjoint, so the frames are distinct.
  std::vector<int> chosen;
  for (int c = 0; c < r; ++c) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (label[i] != c) continue;
      const double d = dist2(x[i], centres[c]);
      if (d < best_d) best_d = d, best = i;
    }
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace digfleet::perception
