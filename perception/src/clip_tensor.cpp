#include "digfleet/perception/clip_tensor.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace digfleet::perception {

cv::Rect2d extended_square(const cv::Rect2d& box, double a) {
  const double b = std::hypot(box.width, box.height);
  const double side = std::max(box.width, box.height) + 2.0 * b / a;
  const double cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  return {cx - side / 2, cy - side / 2, side, side};
}

cv::Mat crop_square(const cv::Mat& image, const cv::Rect2d& square, int size_px) {
  // One affine warp maps the square onto S x S, replicating the border outside the image.
  const double s = size_px / std::max(square.width, 1e-6);
  const cv::Matx23d m(s, 0, -square.x * s, 0, s, -square.y * s);
  cv::Mat out;
  const int interpolation = s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR;
  const cv::Rect inside = cv::Rect(cv::Rect2d(square) & cv::Rect2d(0, 0, image.cols, image.rows));
  if (s < 0.5 && !inside.empty()) {
    // Area averaging for strong downscaling: crop at native resolution first. (A square wholly
    // outside the image, a box carried past its edge, takes the warp below: border pixels.)
    cv::Mat padded;
    const int left = static_cast<int>(std::max(0.0, -square.x)),
              top = static_cast<int>(std::max(0.0, -square.y));
    const int right = static_cast<int>(std::max(0.0, square.x + square.width - image.cols));
    const int bottom = static_cast<int>(std::max(0.0, square.y + square.height - image.rows));
    cv::copyMakeBorder(image(inside), padded, top, bottom, left, right, cv::BORDER_REPLICATE);
    cv::resize(padded, out, {size_px, size_px}, 0, 0, cv::INTER_AREA);
    return out;
  }
  cv::warpAffine(image, out, m, {size_px, size_px}, interpolation, cv::BORDER_REPLICATE);
  return out;
}

const char* flow_preset_name(FlowPreset preset) {
  switch (preset) {
    case FlowPreset::kUltrafast:
      return "ultrafast";
    case FlowPreset::kFast:
      return "fast";
    case FlowPreset::kMedium:
      break;
  }
  return "medium";
}

std::optional<FlowPreset> parse_flow_preset(std::string_view name) {
  for (const FlowPreset preset : kFlowPresets)
    if (name == flow_preset_name(preset)) return preset;
  return std::nullopt;
}

std::string flow_preset_names() {
  std::string names;
  for (const FlowPreset preset : kFlowPresets)
    names += std::string(names.empty() ? "" : ", ") + flow_preset_name(preset);
  return names;
}

namespace {

int dis_preset(FlowPreset preset) {
  switch (preset) {
    case FlowPreset::kUltrafast:
      return cv::DISOpticalFlow::PRESET_ULTRAFAST;
    case FlowPreset::kFast:
      return cv::DISOpticalFlow::PRESET_FAST;
    case FlowPreset::kMedium:
      break;
  }
  return cv::DISOpticalFlow::PRESET_MEDIUM;
}

}  // namespace

double estimate_distance_m(const cv::Rect2d& box, const DepthConfig& config) {
  return config.focal_px * config.person_height_m / std::max(box.height, 1.0);
}

bool square_within_tolerance(const cv::Rect2d& made, const cv::Rect2d& wanted, int size_px,
                             double tolerance_px) {
  if (made == wanted) return true;
  const double crop_px_per_frame_px = size_px / std::max(wanted.width, 1e-6);
  const double tolerance = tolerance_px / crop_px_per_frame_px;  // frame pixels
  return std::abs(made.x - wanted.x) <= tolerance && std::abs(made.y - wanted.y) <= tolerance &&
         std::abs(made.width - wanted.width) <= tolerance &&
         std::abs(made.height - wanted.height) <= tolerance;
}

Result<ClipTensor> build_clip_tensor(const std::vector<cv::Mat>& window,
                                     const std::vector<int>& representative,
                                     const std::vector<std::optional<cv::Rect2d>>& boxes,
                                     const ClipTensorConfig& config, CropMemory* memory,
                                     long first_frame,
                                     std::span<const cv::Point2d> camera_offsets) {
  if (window.empty()) return Error{"clip tensor: empty window"};
  if (boxes.size() != window.size())
    return Error{"clip tensor: one box (or none) per window frame is needed"};
  if (representative.empty()) return Error{"clip tensor: no representative frames"};
  if (!camera_offsets.empty() && camera_offsets.size() != window.size())
    return Error{"clip tensor: one camera offset per window frame is needed"};
  // Frames without a box borrow the nearest frame's box; none at all is an error.
  std::vector<cv::Rect2d> filled(window.size());
  for (std::size_t i = 0; i < window.size(); ++i) {
    int best = -1;
    for (int d = 0; d < static_cast<int>(window.size()) && best < 0; ++d) {
      for (int j : {static_cast<int>(i) - d, static_cast<int>(i) + d}) {
        if (j >= 0 && j < static_cast<int>(window.size()) && boxes[static_cast<std::size_t>(j)]) {
          best = j;
          break;
        }
      }
    }
    if (best < 0) return Error{kNobodyInWindow};
    filled[i] = *boxes[static_cast<std::size_t>(best)];
  }
  const int S = config.crop.size_px;
  ClipTensor tensor;
  tensor.frames = static_cast<int>(representative.size());
  tensor.size = S;
  tensor.data.assign(static_cast<std::size_t>(tensor.frames) * ClipTensor::kChannels * S * S, 0.f);
  if (memory) memory->frames.erase(memory->frames.begin(), memory->frames.lower_bound(first_frame));
  cv::Ptr<cv::DISOpticalFlow> flow_engine;  // made at the first frame that needs it
  const int gap = std::max(1, config.flow_gap_frames);
  const int flow_side = S * std::max(1, config.flow_supersample);
  std::vector<double> distances;
  double flow_sum = 0;
  for (int t = 0; t < tensor.frames; ++t) {
    const int i = representative[static_cast<std::size_t>(t)];
    if (i < 0 || i >= static_cast<int>(window.size()))
      return Error{"clip tensor: representative index out of range"};
    // The partner frame `gap` later, or earlier at the window's end (its flow then looks
    // backwards and is negated).
    const int last = static_cast<int>(window.size()) - 1;
    const int j = i + gap <= last ? i + gap : std::max(0, i - gap);
    const double sign = j > i ? 1.0 : (j < i ? -1.0 : 0.0);
    const double per_frame = sign / std::max(1, std::abs(j - i)) /
                             (static_cast<double>(flow_side) / S);  // flow px -> crop px / frame
    const cv::Rect2d square =
        extended_square(filled[static_cast<std::size_t>(i)], config.crop.user_to_image_ratio);
    tensor.window_frames.push_back(i);
    tensor.squares.push_back(square);
    cv::Mat crop, flow;
    const long frame_number = first_frame + i, partner_number = first_frame + j;
    CropMemory::Entry* known = nullptr;
    if (memory) {
      const auto found = memory->frames.find(frame_number);
      if (found != memory->frames.end() && found->second.partner == partner_number &&
          square_within_tolerance(found->second.square, square, S, memory->tolerance_px)) {
        known = &found->second;
      }
    }
    if (known) {
      crop = known->crop;
      flow = known->flow;
      ++memory->reused;
    } else {
      crop = crop_square(window[static_cast<std::size_t>(i)], square, S);
      cv::Mat grey_a, grey_b, fine_flow;
      cv::cvtColor(crop_square(window[static_cast<std::size_t>(i)], square, flow_side), grey_a,
                   cv::COLOR_BGR2GRAY);
      // The partner's square moved with the scene (the camera's motion between the two frames).
      cv::Rect2d partner_square = square;
      if (!camera_offsets.empty()) {
        partner_square.x += camera_offsets[static_cast<std::size_t>(j)].x -
                            camera_offsets[static_cast<std::size_t>(i)].x;
        partner_square.y += camera_offsets[static_cast<std::size_t>(j)].y -
                            camera_offsets[static_cast<std::size_t>(i)].y;
      }
      cv::cvtColor(crop_square(window[static_cast<std::size_t>(j)], partner_square, flow_side),
                   grey_b, cv::COLOR_BGR2GRAY);
      if (!flow_engine) flow_engine = cv::DISOpticalFlow::create(dis_preset(config.flow_preset));
      flow_engine->calc(grey_a, grey_b, fine_flow);
      if (flow_side == S) {
        flow = fine_flow;
      } else {
        cv::resize(fine_flow, flow, {S, S}, 0, 0, cv::INTER_AREA);
      }
      if (memory) {
        memory->frames[frame_number] = {square, partner_number, crop, flow};
        ++memory->computed;
      }
    }
    const double distance = estimate_distance_m(filled[static_cast<std::size_t>(i)], config.depth);
    distances.push_back(distance);
    for (int y = 0; y < S; ++y) {
      const auto* px = crop.ptr<cv::Vec3b>(y);
      const auto* fl = flow.ptr<cv::Vec2f>(y);
      for (int x = 0; x < S; ++x) {
        tensor.at(t, 0, y, x) = px[x][2] / 255.f;  // R
        tensor.at(t, 1, y, x) = px[x][1] / 255.f;  // G
        tensor.at(t, 2, y, x) = px[x][0] / 255.f;  // B
        const double u = per_frame * fl[x][0], v = per_frame * fl[x][1];
        tensor.at(t, 3, y, x) = static_cast<float>(u);
        tensor.at(t, 4, y, x) = static_cast<float>(v);
        tensor.at(t, 5, y, x) = static_cast<float>(distance / config.depth_scale_m);
        flow_sum += std::hypot(u, v);
      }
    }
  }
  // Standardize RGB over the clip (zero mean, unit variance), as the paper does.
  for (int c = 0; c < 3; ++c) {
    double mean = 0, var = 0;
    const double count = static_cast<double>(tensor.frames) * S * S;
    for (int t = 0; t < tensor.frames; ++t)
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) mean += tensor.at(t, c, y, x);
    mean /= count;
    for (int t = 0; t < tensor.frames; ++t)
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x)
          var += (tensor.at(t, c, y, x) - mean) * (tensor.at(t, c, y, x) - mean);
    const double sd = std::max(std::sqrt(var / count), 1e-3);
    for (int t = 0; t < tensor.frames; ++t)
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x)
          tensor.at(t, c, y, x) = static_cast<float>((tensor.at(t, c, y, x) - mean) / sd);
  }
  std::nth_element(distances.begin(), distances.begin() + static_cast<long>(distances.size() / 2),
                   distances.end());
  tensor.distance_m = distances[distances.size() / 2];
  tensor.mean_flow_px = flow_sum / (static_cast<double>(tensor.frames) * S * S);
  return tensor;
}

}  // namespace digfleet::perception
