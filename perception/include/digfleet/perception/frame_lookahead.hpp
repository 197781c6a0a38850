#pragma once
// A source's frames read in order and kept only while a motion reference may need them: `reach`
// frames either side of the frame asked for, so that a long video is never held whole.

#include <deque>
#include <opencv2/core.hpp>

#include "digfleet/core/result.hpp"
#include "digfleet/perception/video_source.hpp"

namespace digfleet::perception {

class FrameLookahead {
 public:
  // `source` must outlive the lookahead; `reach` >= 0 frames.
  FrameLookahead(VideoSource& source, int reach);

  // Frame `index`, asked for in increasing order (frames more than `reach` before it are let
  // go): nullptr past the source's end; the source's error where it fails to decode.
  Result<const cv::Mat*> at(int index);
  // The frame that frame `index` is compared with for motion, by motion_reference's rule over
  // the whole source: the one `reach` frames later, else the one `reach` earlier, else empty.
  Result<cv::Mat> reference(int index);
  // Frames held now (at most 2 reach + 1 once the first `reach` have been let go).
  int held() const { return static_cast<int>(kept_.size()); }

 private:
  Status read_to(int index);  // reads until frame `index` is held or the source has ended
  void let_go();              // of the frames before keep_from_
  const cv::Mat* held_frame(int index) const;

  VideoSource& source_;
  int reach_;
  std::deque<cv::Mat> kept_;
  int first_ = 0;      // the index of kept_.front() (of the next frame read, when none is held)
  int keep_from_ = 0;  // the earliest frame still needed
  bool ended_ = false;
};

}  // namespace digfleet::perception
