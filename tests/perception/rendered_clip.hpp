#pragma once
// A planned clip rendered for the front end's tests: its frames and the person's box in each (the
// generator's, nothing where the person is out of view).

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "digfleet/synth/clip.hpp"

namespace digfleet::perception::testing_support {

struct RenderedClip {
  std::vector<cv::Mat> frames;
  std::vector<std::optional<cv::Rect2d>> boxes;
};

inline RenderedClip render_with_boxes(const synth::ClipPlan& plan) {
  RenderedClip clip;
  (void)synth::render_clip(plan, [&](int, const synth::RenderedFrame& f) {
    clip.frames.push_back(f.image.clone());
    const auto& b = f.boxes[0];
    clip.boxes.push_back(b.visible
                             ? std::optional<cv::Rect2d>(cv::Rect2d(b.x, b.y, b.width, b.height))
                             : std::nullopt);
    return Status::success();
  });
  return clip;
}

}  // namespace digfleet::perception::testing_support
