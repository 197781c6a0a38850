#pragma once
// The streaming front end against its windows built one by one: what a stream emits must be what
// each of its windows gives alone (window_to_tensor, the window's first frame number carried and
// nothing the stream measured), byte for byte.

#include <gtest/gtest.h>

#include <vector>

#include "centre_detector.hpp"
#include "digfleet/perception/front_end.hpp"

namespace digfleet::perception::testing_support {

// Streams `frames` (21 fps) through a StreamingFrontEnd with a centre detector, expects each
// emitted tensor to equal its window's alone, and returns the number of windows compared.
inline int expect_stream_gives_its_windows(const std::vector<cv::Mat>& frames,
                                           const StreamingConfig& config) {
  StreamingFrontEnd stream(std::make_shared<CountingCentreDetector>(), config);
  CountingCentreDetector detector;
  WindowMemory memory;
  int windows = 0;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    auto out = stream.push(frames[static_cast<std::size_t>(i)], i / 21.0);
    if (!out) continue;
    ++windows;
    const std::vector<cv::Mat> window(frames.begin() + (i + 1 - config.window_frames),
                                      frames.begin() + (i + 1));
    memory.first_frame = i + 1 - config.window_frames;
    memory.camera_offsets.clear();  // measured from the window alone
    const auto alone = window_to_tensor(window, detector, AppearanceMotionEmbedder(),
                                        config.front_end, nullptr, &memory);
    if (!out->tensor.ok() || !alone.ok()) {
      ADD_FAILURE() << "window ending at frame " << i << ": no tensor";
      continue;
    }
    EXPECT_EQ(out->tensor->data, alone->data) << "window ending at frame " << i;
    EXPECT_EQ(out->tensor->distance_m, alone->distance_m) << "window ending at frame " << i;
  }
  return windows;
}

}  // namespace digfleet::perception::testing_support
