#include "stream_video.hpp"

namespace digfleet::app {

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
    interpreter::ClassScores class_scores;
    class_scores.time_s = scores->time_s;
    for (int c = 0; c < perception::kClassCount; ++c) {
      class_scores.probabilities[static_cast<std::size_t>(c)] =
          scores->probabilities[static_cast<std::size_t>(c)];
    }
    add_tokens(segmenter.push(class_scores));
  }
  add_tokens(segmenter.finish());
  if (out.frames == 0) return Error{source.name() + ": no frames"};
  return out;
}

}  // namespace digfleet::app
