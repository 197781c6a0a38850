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

namespace {

// Points of one length in one block, row i at data[i * dims].
struct Points {
  std::size_t dims = 0;
  std::vector<double> data;
  const double* row(int i) const { return data.data() + static_cast<std::size_t>(i) * dims; }
  double* row(int i) { return data.data() + static_cast<std::size_t>(i) * dims; }
};

// squared_distance(a, b) when it is below `bound`, otherwise some value at least `bound`. The
// terms are nonnegative, so a partial sum (or the last term, the time coordinate, alone) that
// reaches the bound proves the whole sum does; a nearest centre found with it is exactly the one
// the full sums give. The time coordinate is tried first: weighted as the shipped models weigh
// it, it alone rules out most centres. (pure)
double squared_distance_below(const double* a, const double* b, std::size_t dims, double bound) {
  const std::size_t last = dims - 1;
  const double time_term = (a[last] - b[last]) * (a[last] - b[last]);
  if (time_term >= bound) return time_term;
  double s = 0;
  for (std::size_t k = 0; k < last; ++k) {
    s += (a[k] - b[k]) * (a[k] - b[k]);
    if ((k & 31) == 31 && s >= bound) return s;
  }
  return s + (a[last] - b[last]) * (a[last] - b[last]);
}

// The squared distance |a - b|^2, summed in index order. (pure)
double squared_distance(const double* a, const double* b, std::size_t dims) {
  return squared_distance_below(a, b, dims, std::numeric_limits<double>::infinity());
}

}  // namespace

Result<std::vector<int>> select_representative_frames(
    const std::vector<std::vector<float>>& features, const FrameSelectionConfig& config) {
  const int n = static_cast<int>(features.size());
  const int r = config.frames;
  if (r < 1) return Error{"frame selection: frames (r) must be at least 1"};
  if (config.max_iterations < 1)
    return Error{"frame selection: max_iterations must be at least 1, not " +
                 std::to_string(config.max_iterations)};
  if (n < r) {
    return Error{"frame selection: the window has " + std::to_string(n) +
                 " frames, fewer than r = " + std::to_string(r)};
  }
  const std::size_t dims = features.front().size();
  for (const auto& f : features) {
    if (f.size() != dims) return Error{"frame selection: feature vectors differ in length"};
  }
  // Points: features plus the scaled time position (the last coordinate), so clusters are also
  // coherent in time.
  const double time_scale =
      config.time_weight * std::sqrt(static_cast<double>(std::max<std::size_t>(dims, 1)));
  Points x{dims + 1, {}};
  x.data.reserve(static_cast<std::size_t>(n) * x.dims);
  for (int i = 0; i < n; ++i) {
    x.data.insert(x.data.end(), features[i].begin(), features[i].end());
    x.data.push_back(time_scale * (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0));
  }
  Points centres{x.dims, std::vector<double>(static_cast<std::size_t>(r) * x.dims)};
  auto set_centre = [&](int c, int point) {
    std::copy(x.row(point), x.row(point) + x.dims, centres.row(c));
  };
  // k-means++ initialization.
  Rng rng(config.seed);
  set_centre(0, static_cast<int>(rng.uniform_int(0, n - 1)));
  std::vector<double> nearest(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  for (int placed = 1; placed < r; ++placed) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], squared_distance_below(x.row(i), centres.row(placed - 1),
                                                               x.dims, nearest[i]));
      total += nearest[i];
    }
    int pick = 0;
    if (total <= 0) {
      pick = placed;  // all points coincide: spread by index
    } else {
      double u = rng.uniform() * total;
      for (pick = 0; pick < n - 1 && u >= nearest[pick]; ++pick) u -= nearest[pick];
    }
    set_centre(placed, pick);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  Points sums{x.dims, std::vector<double>(centres.data.size())};
  std::vector<int> counts(static_cast<std::size_t>(r));
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int c = 0; c < r; ++c) {
        const double d = squared_distance_below(x.row(i), centres.row(c), x.dims, best_d);
        if (d < best_d) best_d = d, best = c;
      }
      if (label[i] != best) label[i] = best, changed = true;
    }
    // Recompute centres; an empty cluster takes the point farthest from its centre.
    std::fill(sums.data.begin(), sums.data.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    for (int i = 0; i < n; ++i) {
      double* sum = sums.row(label[i]);
      for (std::size_t k = 0; k < x.dims; ++k) sum[k] += x.row(i)[k];
      ++counts[label[i]];
    }
    for (int c = 0; c < r; ++c) {
      if (counts[c] == 0) {
        int far = 0;
        double far_d = -1;
        for (int i = 0; i < n; ++i) {
          const double d = squared_distance(x.row(i), centres.row(label[i]), x.dims);
          if (counts[label[i]] > 1 && d > far_d) far_d = d, far = i;
        }
        --counts[label[far]];
        label[far] = c;
        counts[c] = 1;
        set_centre(c, far);
        changed = true;
        continue;
      }
      const double* sum = sums.row(c);
      for (std::size_t k = 0; k < x.dims; ++k) centres.row(c)[k] = sum[k] / counts[c];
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
      const double d = squared_distance(x.row(i), centres.row(c), x.dims);
      if (d < best_d) best_d = d, best = i;
    }
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace digfleet::perception
