#pragma once
// Motion as a cue for which detection is the person: someone gesturing moves between frames, a
// person-shaped building edge or parked car does not.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "digfleet/perception/person_detector.hpp"

namespace digfleet::perception {

// How much each box's content changed between two frames of the same size: the mean absolute
// grey-level difference inside the box (clipped to the frame) less the frame's median one (the
// sensor's noise and flicker), in grey levels (0..255), never below 0; 0 for a box outside the
// frame. (pure)
std::vector<double> box_motion(const cv::Mat& bgr, const cv::Mat& reference_bgr,
                               const std::vector<Detection>& detections);

// The frame that frame `index` of a sequence is compared with for motion: the one `gap_frames`
// later (the frame the flow pairs it with), else the one `gap_frames` earlier; empty when the
// sequence has neither. (pure; the returned header shares the frame's pixels)
cv::Mat motion_reference(const std::vector<cv::Mat>& frames, int index, int gap_frames);
// The same rule as an index into a sequence of `count` frames. (pure)
std::optional<int> motion_reference_index(int index, int gap_frames, int count);

// The detections reordered, best first, by score + weight * min(1, motion / full_motion_grey),
// where a box that mostly overlaps another (half of the smaller one's area) takes the larger
// motion of the two: a part of a moving person does not outrank the whole. Scores are kept as
// they were, and equal keys keep their order. (pure)
std::vector<Detection> rank_by_motion(std::vector<Detection> detections,
                                      const std::vector<double>& motion, double weight,
                                      double full_motion_grey);

}  // namespace digfleet::perception
