#include "digfleet/perception/frame_lookahead.hpp"

#include <algorithm>

#include "digfleet/perception/motion_cue.hpp"

namespace digfleet::perception {

FrameLookahead::FrameLookahead(VideoSource& source, int reach)
    : source_(source), reach_(std::max(0, reach)) {}

void FrameLookahead::let_go() {
  while (!kept_.empty() && first_ < keep_from_) {
    kept_.pop_front();
    ++first_;
  }
}

Status FrameLookahead::read_to(int index) {
  while (!ended_ && first_ + held() <= index) {
    auto frame = source_.next();
    if (!frame) return frame.error();
    if (!frame->has_value()) {
      ended_ = true;
      break;
    }
    kept_.push_back(std::move((*frame)->image));
    let_go();
  }
  return Status::success();
}

const cv::Mat* FrameLookahead::held_frame(int index) const {
  if (index < first_ || index >= first_ + held()) return nullptr;
  return &kept_[static_cast<std::size_t>(index - first_)];
}

Result<const cv::Mat*> FrameLookahead::at(int index) {
  keep_from_ = std::max(keep_from_, index - reach_);
  let_go();
  if (auto read = read_to(index); !read) return read.error();
  return held_frame(index);
}

Result<cv::Mat> FrameLookahead::reference(int index) {
  if (auto read = read_to(index + reach_); !read) return read.error();
  // Frame index + reach is held now unless the source ended before it, so the frames read so
  // far stand for the whole source here.
  const auto reference = motion_reference_index(index, reach_, first_ + held());
  const cv::Mat* frame = reference ? held_frame(*reference) : nullptr;
  return frame ? *frame : cv::Mat();
}

}  // namespace digfleet::perception
