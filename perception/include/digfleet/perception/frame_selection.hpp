#pragma once
// Representative frames (paper section 2.4, eq. 2): K-means over per-frame feature vectors, the
// frame nearest each centroid, returned in time order. The embedding is pluggable.

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet::perception {

class FrameEmbedder {
 public:
  FrameEmbedder() = default;
  FrameEmbedder(const FrameEmbedder&) = delete;
  FrameEmbedder& operator=(const FrameEmbedder&) = delete;
  virtual ~FrameEmbedder() = default;
  // One feature vector per frame of a window (all the same length).
  virtual std::vector<std::vector<float>> embed(const std::vector<cv::Mat>& frames) const = 0;
};

// The default, needing no download: a 16x12 grey thumbnail (appearance) plus a 16x12 map of the
// absolute difference to the previous frame (motion energy), each frame's vector standardized
// across the window so that the small changes of a far-away person count.
class AppearanceMotionEmbedder final : public FrameEmbedder {
 public:
  std::vector<std::vector<float>> embed(const std::vector<cv::Mat>& frames) const override;
  // The per-frame part: a frame's 16x12 grey thumbnail (CV_32F in [0, 1]). A stream keeps the
  // thumbnails of its window, so each frame is shrunk once rather than in every window it is in.
  static cv::Mat thumbnail(const cv::Mat& bgr);
  // The window part: the vectors embed() gives for the frames these thumbnails came from. The
  // first thumbnail's motion energy is zero, as the first frame's is in embed(). (pure)
  static std::vector<std::vector<float>> embed_thumbnails(const std::vector<cv::Mat>& thumbnails);
};

struct FrameSelectionConfig {
  int frames = 8;            // r, the representative frames per window
  double time_weight = 1.0;  // weight of the frame's position in time as an extra feature
  int max_iterations = 50;   // Lloyd iterations
  std::uint64_t seed = 1;    // k-means++ initialization
};

// Indices (into `features`) of r distinct representative frames in increasing order.
// Errors when the window has fewer frames than r.
Result<std::vector<int>> select_representative_frames(
    const std::vector<std::vector<float>>& features, const FrameSelectionConfig& config);

}  // namespace digfleet::perception
