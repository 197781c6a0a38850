#include "digfleet/perception/person_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "digfleet/perception/motion_cue.hpp"

namespace digfleet::perception {

cv::Rect2d tracked_search_region(const cv::Rect2d& last) {
  const double w = std::max(96.0, 3.0 * last.width), h = std::max(96.0, 1.8 * last.height);
  return {last.x + last.width / 2 - w / 2, last.y + last.height / 2 - h / 2, w, h};
}

PersonSearch::PersonSearch(PersonDetector& detector, PersonSearchConfig config,
                           std::optional<cv::Rect2d> last_seen)
    : detector_(detector), config_(config), tracker_(config.tracker), last_(last_seen) {}

Result<std::vector<Detection>> PersonSearch::search(const cv::Mat& bgr, const cv::Mat& reference) {
  Result<std::vector<Detection>> detections = std::vector<Detection>{};
  searched_again_ = false;
  if (last_) {
    detections = detector_.detect_in(bgr, tracked_search_region(*last_));
    if (!detections) return detections.error();
    region_misses_ = detections->empty() ? region_misses_ + 1 : 0;
  }
  if (detections->empty() &&
      (!last_ || region_misses_ >= std::max(1, config_.region_misses_before_whole_frame))) {
    detections = detector_.detect(bgr);
    if (!detections) return detections.error();
    if (!detections->empty()) region_misses_ = 0;
    searched_again_ = config_.reacquire && last_.has_value();
    const AcquisitionConfig& acquisition = config_.acquisition;
    if (detections->size() > 1 && acquisition.motion_weight != 0 && !reference.empty()) {
      const std::vector<double> motion = box_motion(bgr, reference, *detections);
      detections = rank_by_motion(std::move(*detections), motion, acquisition.motion_weight,
                                  acquisition.full_motion_grey);
    }
  }
  return detections;
}

std::optional<cv::Rect2d> PersonSearch::follow(const std::vector<Detection>& detections,
                                               bool remembered) {
  if (remembered) region_misses_ = 0;
  const bool again = searched_again_ && !remembered;
  searched_again_ = false;
  const auto box = again ? tracker_.reacquire(detections) : tracker_.update(detections);
  if (box) last_ = box;
  return box;
}

Result<std::optional<cv::Rect2d>> PersonSearch::next(const cv::Mat& bgr, const cv::Mat& reference) {
  auto detections = search(bgr, reference);
  if (!detections) return detections.error();
  return follow(*detections);
}

bool uses_motion(const AcquisitionConfig& config) {
  return config.motion_weight != 0 || config.track_motion_weight != 0;
}

double candidate_track_score(const CandidateTrack& track, const AcquisitionConfig& config) {
  const double full = std::max(1e-9, config.full_motion_grey);
  return track.mean_score + config.track_motion_weight * std::min(1.0, track.mean_motion / full) -
         config.track_drift_weight * track.drift_heights;
}

namespace {

const cv::Mat& reference_at(const std::vector<cv::Mat>& references, std::size_t i) {
  static const cv::Mat none;
  return i < references.size() ? references[i] : none;
}

// The detector's score for a followed box: the best detection of the frame's search that the box
// overlaps (the tracker blends each match into the box), 0 where none does (a bridged miss).
double followed_score(const std::vector<Detection>& detections, const cv::Rect2d& box) {
  double score = 0;
  for (const Detection& d : detections) {
    if (iou(d.box, box) >= 0.3) score = std::max(score, d.score);
  }
  return score;
}

// What a followed sequence did from frame `first` on.
CandidateTrack summarize(const FollowedPerson& followed, std::size_t first,
                         const std::vector<cv::Mat>& frames,
                         const std::vector<cv::Mat>& references) {
  CandidateTrack track;
  double score = 0, motion = 0;
  int motion_frames = 0;
  std::optional<cv::Rect2d> first_box, last_box;
  std::vector<double> heights;
  for (std::size_t i = first; i < frames.size(); ++i) {
    const auto& box = followed.boxes[i];
    if (!box) continue;
    score += followed_score(followed.detections[i], *box);
    if (!first_box) first_box = box;
    last_box = box;
    heights.push_back(box->height);
    const cv::Mat& reference = reference_at(references, i);
    if (!reference.empty()) {
      motion += box_motion(frames[i], reference, {{*box, 1.0}}).front();
      ++motion_frames;
    }
  }
  const std::size_t counted = frames.size() - first;
  track.mean_score = counted > 0 ? score / static_cast<double>(counted) : 0;
  track.mean_motion = motion_frames > 0 ? motion / motion_frames : 0;
  if (first_box) {
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    const double height = std::max(1.0, heights[heights.size() / 2]);
    const double dx = (last_box->x + last_box->width / 2) - (first_box->x + first_box->width / 2);
    const double dy = (last_box->y + last_box->height / 2) - (first_box->y + first_box->height / 2);
    track.drift_heights = std::hypot(dx, dy) / height;
  }
  return track;
}

using RememberedDetections = std::vector<std::optional<std::vector<Detection>>>;

// Frames from `start` on, searched and followed by `person` (or followed at the detections
// remembered for them).
Status follow_from(PersonSearch& person, std::size_t start, const std::vector<cv::Mat>& frames,
                   const std::vector<cv::Mat>& references, FollowedPerson& out,
                   const RememberedDetections& remembered = {}) {
  for (std::size_t i = start; i < frames.size(); ++i) {
    if (i < remembered.size() && remembered[i]) {
      out.boxes[i] = person.follow(*remembered[i], /*remembered=*/true);
      out.detections[i] = *remembered[i];
      continue;
    }
    auto detections = person.search(frames[i], reference_at(references, i));
    if (!detections) return detections.error();
    out.boxes[i] = person.follow(*detections);
    out.detections[i] = std::move(*detections);
  }
  out.last_seen = person.last_seen();
  return Status::success();
}

}  // namespace

Result<FollowedPerson> follow_person(PersonDetector& detector, const PersonSearchConfig& config,
                                     const std::vector<cv::Mat>& frames,
                                     const std::vector<cv::Mat>& references,
                                     std::optional<cv::Rect2d> last_seen,
                                     const RememberedDetections& remembered) {
  FollowedPerson out;
  out.detections.resize(frames.size());
  out.boxes.resize(frames.size());
  PersonSearch person(detector, config, last_seen);
  const int candidates = config.acquisition.candidate_tracks;
  if (last_seen || candidates <= 1) {
    if (Status s = follow_from(person, 0, frames, references, out, remembered); !s)
      return s.error();
    return out;
  }
  // Nobody tracked: whole-frame searches until someone is found, then one track per candidate.
  for (std::size_t i = 0; i < frames.size(); ++i) {
    auto detections = person.search(frames[i], reference_at(references, i));
    if (!detections) return detections.error();
    if (detections->size() <= 1) {
      // Nobody, or one person to start on: the plain search goes on from here.
      out.boxes[i] = person.follow(*detections);
      out.detections[i] = std::move(*detections);
      if (!out.boxes[i]) continue;
      if (Status s = follow_from(person, i + 1, frames, references, out); !s) return s.error();
      return out;
    }
    // Candidates are probed with region searches alone: a candidate that is no person is missed
    // around itself, and the whole-frame searches its misses would start cost 20 region
    // searches each. The track kept is followed again as configured when its probe had such
    // misses (otherwise the probe is what the configured search would have done).
    PersonSearchConfig probe = config;
    probe.region_misses_before_whole_frame = std::numeric_limits<int>::max();
    const int misses_before_whole = std::max(1, config.region_misses_before_whole_frame);
    // A track copied from the frames before the fork, started by `candidate` on detection c.
    const auto start_on = [&](std::size_t c, PersonSearch& candidate) {
      FollowedPerson track = out;
      // The frame's detections with this candidate first: the tracker starts on the first.
      std::vector<Detection> ordered = *detections;
      std::rotate(ordered.begin(), ordered.begin() + static_cast<long>(c),
                  ordered.begin() + static_cast<long>(c) + 1);
      track.boxes[i] = candidate.follow(ordered);
      track.detections[i] = std::move(ordered);
      return track;
    };
    std::optional<FollowedPerson> best;
    std::size_t best_candidate = 0;
    double best_score = 0;
    const std::size_t tried = std::min<std::size_t>(detections->size(), candidates);
    for (std::size_t c = 0; c < tried; ++c) {
      PersonSearch candidate(detector, probe);
      FollowedPerson track = start_on(c, candidate);
      if (Status s = follow_from(candidate, i + 1, frames, references, track); !s) return s.error();
      const double score =
          candidate_track_score(summarize(track, i, frames, references), config.acquisition);
      if (!best || score > best_score)
        best = std::move(track), best_candidate = c, best_score = score;
    }
    int misses = 0, longest_misses = 0;
    for (std::size_t k = i + 1; k < frames.size(); ++k) {
      misses = best->detections[k].empty() ? misses + 1 : 0;
      longest_misses = std::max(longest_misses, misses);
    }
    if (longest_misses >= misses_before_whole) {
      PersonSearch candidate(detector, config);
      best = start_on(best_candidate, candidate);
      if (Status s = follow_from(candidate, i + 1, frames, references, *best); !s) return s.error();
    }
    best->tracks_tried = static_cast<int>(tried);
    return std::move(*best);
  }
  out.last_seen = person.last_seen();
  return out;
}

}  // namespace digfleet::perception
