#include "digfleet/perception/front_end.hpp"

#include <algorithm>
#include <chrono>

#include "digfleet/perception/motion_cue.hpp"

namespace digfleet::perception {
namespace {
double since_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}
}  // namespace

std::vector<std::optional<cv::Rect2d>> representative_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes, const std::vector<int>& representative,
    bool steady, std::span<const cv::Point2d> camera_offsets) {
  std::vector<std::optional<cv::Rect2d>> kept(boxes.size());
  for (int index : representative) {
    if (index >= 0 && index < static_cast<int>(boxes.size())) {
      kept[static_cast<std::size_t>(index)] = boxes[static_cast<std::size_t>(index)];
    }
  }
  return steady ? steady_boxes_in_scene(kept, camera_offsets) : kept;
}

std::vector<cv::Point2d> window_camera_offsets(const std::vector<cv::Mat>& window,
                                               const FrontEndConfig& config) {
  if (!config.camera_motion.compensate) return {};
  return camera_offsets(window, config.camera_motion);
}

Result<ClipTensor> known_boxes_to_tensor(const std::vector<cv::Mat>& window,
                                         const std::vector<std::optional<cv::Rect2d>>& boxes,
                                         const FrameEmbedder& embedder,
                                         const FrontEndConfig& config,
                                         std::span<const cv::Point2d> camera_offsets) {
  auto representative = select_representative_frames(embedder.embed(window), config.selection);
  if (!representative) return representative.error();
  const std::vector<cv::Point2d> offsets =
      !config.camera_motion.compensate || camera_offsets.size() == window.size()
          ? std::vector<cv::Point2d>(camera_offsets.begin(), camera_offsets.end())
          : window_camera_offsets(window, config);
  return build_clip_tensor(
      window, *representative,
      representative_boxes(boxes, *representative, config.steady_boxes, offsets), config.tensor,
      nullptr, 0, offsets);
}

Result<ClipTensor> window_to_tensor(const std::vector<cv::Mat>& window, PersonDetector& detector,
                                    const FrameEmbedder& embedder, const FrontEndConfig& config,
                                    FrontEndTimings* timings, WindowMemory* memory) {
  const auto started = std::chrono::steady_clock::now();
  const auto features = embedder.embed(window);
  const double embedding_ms = since_ms(started);
  auto tensor = window_to_tensor(window, features, detector, config, timings, memory);
  if (timings) timings->selection_ms += embedding_ms;
  return tensor;
}

Result<ClipTensor> window_to_tensor(const std::vector<cv::Mat>& window,
                                    const std::vector<std::vector<float>>& features,
                                    PersonDetector& detector, const FrontEndConfig& config,
                                    FrontEndTimings* timings, WindowMemory* memory) {
  if (features.size() != window.size()) {
    return Error{"front end: " + std::to_string(features.size()) +
                 " frame features for a window of " + std::to_string(window.size()) + " frames"};
  }
  auto t0 = std::chrono::steady_clock::now();
  auto representative = select_representative_frames(features, config.selection);
  if (!representative) return representative.error();
  if (timings) timings->selection_ms = since_ms(t0);
  t0 = std::chrono::steady_clock::now();
  std::vector<std::optional<cv::Rect2d>> boxes(window.size());
  if (memory)
    memory->detections.erase(memory->detections.begin(),
                             memory->detections.lower_bound(memory->first_frame));
  // The person followed over the representative frames: from the last window's box, or from
  // candidate tracks when nobody is followed yet (follow_person); frames an earlier window
  // searched are followed at what it found.
  const bool motion = uses_motion(config.search.acquisition);
  std::vector<cv::Mat> frames, references;
  std::vector<std::optional<std::vector<Detection>>> remembered;
  for (int index : *representative) {
    frames.push_back(window[static_cast<std::size_t>(index)]);
    references.push_back(motion ? motion_reference(window, index, config.tensor.flow_gap_frames)
                                : cv::Mat());
    std::optional<std::vector<Detection>> known;
    if (memory) {
      if (const auto found = memory->detections.find(memory->first_frame + index);
          found != memory->detections.end())
        known = found->second;
    }
    remembered.push_back(std::move(known));
  }
  auto followed = follow_person(detector, config.search, frames, references,
                                memory ? memory->last_seen : std::nullopt, remembered);
  if (!followed) return followed.error();
  for (std::size_t i = 0; i < representative->size(); ++i) {
    const int index = (*representative)[i];
    boxes[static_cast<std::size_t>(index)] = followed->boxes[i];
    if (memory && !followed->detections[i].empty())
      memory->detections[memory->first_frame + index] = followed->detections[i];
  }
  if (memory && followed->last_seen) memory->last_seen = followed->last_seen;
  const std::vector<cv::Point2d> offsets =
      !config.camera_motion.compensate ? std::vector<cv::Point2d>{}
      : memory && memory->camera_offsets.size() == window.size()
          ? memory->camera_offsets
          : camera_offsets(window, config.camera_motion);
  if (config.steady_boxes) boxes = steady_boxes_in_scene(boxes, offsets);
  if (timings) timings->detection_ms = since_ms(t0);
  t0 = std::chrono::steady_clock::now();
  auto tensor = build_clip_tensor(window, *representative, boxes, config.tensor,
                                  memory ? &memory->crops : nullptr,
                                  memory ? memory->first_frame : 0, offsets);
  if (timings) timings->tensor_ms = since_ms(t0);
  return tensor;
}

StreamingFrontEnd::StreamingFrontEnd(std::shared_ptr<PersonDetector> detector,
                                     StreamingConfig config)
    : detector_(std::move(detector)), config_(config) {
  memory_.crops.tolerance_px = config_.crop_reuse_tolerance_px;
}

std::optional<StreamingFrontEnd::Output> StreamingFrontEnd::push(const cv::Mat& bgr,
                                                                 double time_s) {
  window_.push_back(bgr.clone());
  thumbnails_.push_back(AppearanceMotionEmbedder::thumbnail(bgr));
  const CameraMotionConfig& camera_motion = config_.front_end.camera_motion;
  if (camera_motion.compensate) {
    // Each frame is measured once, against the one before it; each window chains its own.
    cv::Mat image = camera_motion_image(bgr, camera_motion);
    scene_shifts_.push_back(last_motion_image_.empty()
                                ? cv::Point2d(0, 0)
                                : scene_shift(last_motion_image_, image, camera_motion));
    last_motion_image_ = std::move(image);
  }
  if (static_cast<int>(window_.size()) > config_.window_frames) {
    window_.pop_front();
    thumbnails_.pop_front();
    if (!scene_shifts_.empty()) scene_shifts_.pop_front();
  }
  ++frames_seen_;
  if (static_cast<int>(window_.size()) < config_.window_frames) return std::nullopt;
  if ((frames_seen_ - config_.window_frames) % config_.stride != 0) return std::nullopt;
  const std::vector<cv::Mat> window(window_.begin(), window_.end());
  const auto features =
      AppearanceMotionEmbedder::embed_thumbnails({thumbnails_.begin(), thumbnails_.end()});
  memory_.first_frame = frames_seen_ - static_cast<long>(window_.size());
  memory_.camera_offsets = window_offsets(
      std::vector<cv::Point2d>(scene_shifts_.begin(), scene_shifts_.end()), camera_motion);
  return Output{
      time_s, window_to_tensor(window, features, *detector_, config_.front_end, nullptr, &memory_)};
}

}  // namespace digfleet::perception
