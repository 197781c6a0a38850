#include "stream_video.hpp"

namespace digfleet::app {

namespace {

interpreter::ClassScores class_scores(double time_s,
                                      const perception::ClassProbabilities& probabilities) {
  interpreter::ClassScores out;
  out.time_s = time_s;
  for (int c = 0; c < perception::kClassCount; ++c) {
    out.probabilities[static_cast<std::size_t>(c)] = probabilities[static_cast<std::size_t>(c)];
  }
  return out;
}

void append(std::vector<interpreter::GestureToken>& to,
            const std::vector<interpreter::GestureToken>& tokens) {
  to.insert(to.end(), tokens.begin(), tokens.end());
}

}  // namespace

std::vector<interpreter::GestureToken> segment_windows(
    const std::vector<perception::WindowScores>& windows, int average_windows,
    const interpreter::SegmenterConfig& segmenter) {
  perception::WindowAverager averager(average_windows);
  interpreter::TokenSegmenter segment(segmenter);
  perception::ClassProbabilities nobody{};
  nobody[perception::kClassCount - 1] = 1.0;
  std::vector<interpreter::GestureToken> tokens;
  for (const auto& w : windows) {
    const auto mean =
        averager.push(w.person_found ? std::optional(w.window_probabilities) : std::nullopt);
    append(tokens, segment.push(class_scores(w.time_s, mean.value_or(nobody))));
  }
  append(tokens, segment.finish());
  return tokens;
}

Result<StreamedVideo> stream_video(perception::VideoSource& source,
                                   perception::StreamRecognizer& recognizer, int stride_frames,
                                   interpreter::SegmenterConfig segmenter_config,
                                   double max_seconds, const StreamCallbacks& callbacks) {
  segmenter_config.window_period_s = stride_frames / source.fps();
  if (auto valid = interpreter::validate(segmenter_config); !valid) return valid.error();
  interpreter::TokenSegmenter segmenter(segmenter_config);
  StreamedVideo out;
  auto add_tokens = [&](const std::vector<interpreter::GestureToken>& found) {
    for (const auto& token : found) {
      out.tokens.push_back(token);
      if (callbacks.on_token) callbacks.on_token(token);
    }
  };
  while (true) {
    auto frame = source.next();
    if (!frame) return frame.error();
    if (!frame->has_value()) break;
    const double t = (*frame)->time_s;
    if (max_seconds > 0 && t > max_seconds) break;
    ++out.frames;
    auto scores = recognizer.push((*frame)->image, t);
    if (!scores) continue;
    out.windows.push_back(*scores);
    if (callbacks.on_window) callbacks.on_window(*scores);
    add_tokens(segmenter.push(class_scores(scores->time_s, scores->probabilities)));
  }
  add_tokens(segmenter.finish());
  if (out.frames == 0) return Error{source.name() + ": no frames"};
  return out;
}

}  // namespace digfleet::app
