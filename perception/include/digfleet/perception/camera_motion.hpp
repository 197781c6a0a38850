#pragma once
// The camera's own motion across a window, measured from the frames and taken out of the crops.
// A robot's camera shakes (the generator's `camera_shake`: 2-9 Hz, up to about 4 pixels), and a
// crop at a fixed square then sees the whole scene slide: the person wobbles in it, and the flow
// between a frame and the one 3 frames later holds the slide, larger at 30 m than the arm's own
// motion. The background's shift between consecutive frames is measured by phase correlation
// (a translation: what a small yaw and pitch do to a far scene), chained over the window into
// each frame's offset, and the front end then places the boxes' steady line in the scene's
// coordinates and each flow partner's crop where the scene moved to.

#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

namespace digfleet::perception {

struct CameraMotionConfig {
  bool compensate = false;  // measure the camera's motion and take it out of the crops
  // The frames are measured at this fraction of their size (area-averaged grey): 0.5 turns a
  // 640 x 480 frame into 320 x 240: about 2 ms a pair on one core, within a quarter of a pixel
  // (phase correlation's sub-pixel peak leans towards whole pixels: 0.3 reads 0.15, 1.5 reads
  // 1.75; a least-squares refinement was tried and dropped, since what else moves in a scene
  // pulled it by a third of a pixel a frame where the camera stood still).
  double scale = 0.5;
  // A shift is not trusted (taken as none) when phase correlation's peak is under
  // `min_response` (a frame without texture) or the two frames, so aligned, correlate under
  // `min_correlation` (a cut in the video: consecutive frames of one scene correlate at 0.9 and
  // more).
  double min_response = 0.05;
  double min_correlation = 0.5;
  // Nor a shift larger than this fraction of the frame's width (12.8 pixels at 640): the
  // generator's shake moves a frame by at most about 4 pixels from the one before.
  double max_shift_fraction = 0.02;
  // A window whose frames' shifts have a root mean square under this (pixels a frame) is a
  // still camera, and nothing is taken out of it: on the generator's still test clips sensor
  // noise, compression and what moves in the scene read 0.1-0.2 pixels a frame (a few, 0.8) and,
  // chained over 84 frames, walk 5-9 pixels away; its shake reads 1-2.6 pixels a frame.
  double min_shake_px = 1.0;
  // Nor one whose shifts add up to more than this fraction of the path they trace: a shake goes
  // back and forth (the generator's add up to 0.46 of their path at most, most under 0.1), where
  // a pan, or phase correlation following a person who walks across close by, goes one way
  // (0.65-0.95 on the generator's still clips that read over 1 pixel a frame).
  double max_drift_ratio = 0.5;
};

// A frame as the measurement uses it: grey, floating point, `config.scale` of its size.
cv::Mat camera_motion_image(const cv::Mat& bgr, const CameraMotionConfig& config);

// The shift of the scene from frame `from` to frame `to` (pixels of the full-size frame: a point
// of the static scene at p in `from` is at p + shift in `to`), from two camera_motion_image()s;
// (0, 0) when the measurement is not trusted.
cv::Point2d scene_shift(const cv::Mat& from_image, const cv::Mat& to_image,
                        const CameraMotionConfig& config);

// Each frame's offset from the consecutive frames' shifts (shifts[k]: from frame k - 1 to frame
// k; shifts[0] is not used): offsets[0] = (0, 0), offsets[k] = offsets[k - 1] + shifts[k]. (pure)
std::vector<cv::Point2d> chain_shifts(std::span<const cv::Point2d> shifts);

// Each frame's measured shift from the frame before it (scene_shift; shifts[0] = (0, 0)): a video
// measured once, its windows' offsets chained from its slices.
std::vector<cv::Point2d> scene_shifts(const std::vector<cv::Mat>& frames,
                                      const CameraMotionConfig& config);

// A window's offsets from its frames' shifts: chain_shifts(), or all (0, 0) when the window's
// camera did not shake (CameraMotionConfig::min_shake_px, max_drift_ratio). (pure)
std::vector<cv::Point2d> window_offsets(std::span<const cv::Point2d> shifts,
                                        const CameraMotionConfig& config);

// Each frame's offset: where the static scene has moved to since the window's first frame, the
// consecutive frames' measured shifts chained (window_offsets).
std::vector<cv::Point2d> camera_offsets(const std::vector<cv::Mat>& window,
                                        const CameraMotionConfig& config);

// The boxes moved by -offsets (image to scene coordinates) or +offsets (scene to image): frame
// k's box by offsets[k] times `sign`. Frames without a box stay without. (pure)
std::vector<std::optional<cv::Rect2d>> shift_boxes(
    const std::vector<std::optional<cv::Rect2d>>& boxes, std::span<const cv::Point2d> offsets,
    double sign);

// steady_boxes() in the scene's coordinates: the least-squares line through the centres is
// fitted after the camera's offsets are taken out, and each frame's steady box is put back where
// the camera saw the scene then, so the person keeps still in the crops while the camera shakes.
// No offsets: steady_boxes() itself. (pure)
std::vector<std::optional<cv::Rect2d>> steady_boxes_in_scene(
    const std::vector<std::optional<cv::Rect2d>>& boxes, std::span<const cv::Point2d> offsets);

}  // namespace digfleet::perception
