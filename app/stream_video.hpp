#pragma once
// One video through the streaming recognizer and the interpreter's token segmenter: what
// `digfleet recognize` shows and `digfleet eval-stream` scores.

#include <functional>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/segmenter.hpp"
#include "digfleet/perception/stream_recognizer.hpp"
#include "digfleet/perception/video_source.hpp"

namespace digfleet::app {

struct StreamedVideo {
  int frames = 0;  // frames read from the source
  std::vector<perception::WindowScores> windows;
  std::vector<interpreter::GestureToken> tokens;
};

struct StreamCallbacks {
  std::function<void(const perception::WindowScores&)> on_window;  // as each window is scored
  std::function<void(const interpreter::GestureToken&)> on_token;  // as each token is complete
};

// Reads `source` to its end, or to `max_seconds` of stream (0: no limit), pushing every frame
// into the recognizer and every window's scores into a segmenter made from `segmenter` with its
// window period set to `stride_frames` over the source's frame rate. A source without frames, or
// one that fails mid-stream, is an error naming it.
Result<StreamedVideo> stream_video(perception::VideoSource& source,
                                   perception::StreamRecognizer& recognizer, int stride_frames,
                                   interpreter::SegmenterConfig segmenter, double max_seconds = 0,
                                   const StreamCallbacks& callbacks = {});

// The tokens a stream's windows give with another mean and segmenter: each window's own
// probabilities (WindowScores::window_probabilities) averaged over the last `average_windows`
// that found the person, as the recognizer does, then segmented. With the recognizer's settings
// these are the tokens stream_video found. `segmenter.window_period_s` must be set.
std::vector<interpreter::GestureToken> segment_windows(
    const std::vector<perception::WindowScores>& windows, int average_windows,
    const interpreter::SegmenterConfig& segmenter);

}  // namespace digfleet::app
