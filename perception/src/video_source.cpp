#include "digfleet/perception/video_source.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;

class CaptureSource final : public VideoSource {
 public:
  CaptureSource(cv::VideoCapture capture, cv::Mat first, std::string name, double fps,
                long declared_frames)
      : capture_(std::move(capture)),
        first_(std::move(first)),
        name_(std::move(name)),
        fps_(fps),
        size_(first_.size()),
        declared_(declared_frames) {}

  Result<std::optional<Frame>> next() override {
    if (done_) return std::optional<Frame>{};
    Frame frame;
    if (!first_.empty()) {
      frame.image = std::move(first_);  // decoded at open; no seek back (inexact for H.264)
      first_ = cv::Mat();
    } else if (!capture_.read(frame.image) || frame.image.empty()) {
      done_ = true;
      // Containers other than our AVI may only estimate their frame count: allow 2 % slack.
      const long slack = std::max(2L, declared_ / 50);
      if (declared_ > 0 && index_ < declared_ - slack) {
        return Error{name_ + ": truncated or corrupt at frame " + std::to_string(index_) + " of " +
                     std::to_string(declared_) + " declared"};
      }
      return std::optional<Frame>{};
    }
    if (frame.image.size() != size_ || frame.image.type() != CV_8UC3) {
      done_ = true;
      return Error{name_ + ": frame " + std::to_string(index_) +
                   " has an unexpected size or format"};
    }
    frame.index = index_++;
    frame.time_s = frame.index / fps_;
    return std::optional<Frame>{std::move(frame)};
  }
  double fps() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string name() const override { return name_; }

 private:
  cv::VideoCapture capture_;  // released by its destructor
  cv::Mat first_;
  std::string name_;
  double fps_;
  cv::Size size_;
  long declared_;
  int index_ = 0;
  bool done_ = false;
};

class ImageFolderSource final : public VideoSource {
 public:
  ImageFolderSource(std::vector<fs::path> files, std::string name, double fps, cv::Size size)
      : files_(std::move(files)), name_(std::move(name)), fps_(fps), size_(size) {}
  Result<std::optional<Frame>> next() override {
    if (index_ >= files_.size()) return std::optional<Frame>{};
    Frame frame;
    frame.image = cv::imread(files_[index_].string(), cv::IMREAD_COLOR);
    if (frame.image.empty())
      return Error{files_[index_].string() + ": cannot decode image (frame " +
                   std::to_string(index_) + ")"};
    if (frame.image.size() != size_) {
      return Error{files_[index_].string() + ": image size differs from the first image's (frame " +
                   std::to_string(index_) + ")"};
    }
    frame.index = static_cast<int>(index_++);
    frame.time_s = frame.index / fps_;
    return std::optional<Frame>{std::move(frame)};
  }
  double fps() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string name() const override { return name_; }

 private:
  std::vector<fs::path> files_;
  std::string name_;
  double fps_;
  cv::Size size_;
  std::size_t index_ = 0;
};

}  // namespace

Result<std::unique_ptr<VideoSource>> open_video_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Error{path.string() + ": video file not found"};
  if (fs::file_size(path, ec) == 0) return Error{path.string() + ": video file is empty"};
  // FFmpeg decodes every container we meet (our MJPEG AVI, H.264 MKV/MP4); OpenCV's own MJPEG
  // reader is the fallback. CAP_ANY would also probe GStreamer and camera backends, which leak.
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) capture.open(path.string(), cv::CAP_OPENCV_MJPEG);
  if (!capture.isOpened()) {
    return Error{path.string() + ": cannot decode video (not a video OpenCV can read)"};
  }
  double fps = capture.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) fps = 21.0;
  const auto declared = static_cast<long>(std::lround(capture.get(cv::CAP_PROP_FRAME_COUNT)));
  // Decode the first frame now: a header that opens but holds no decodable frame is an error here.
  cv::Mat first;
  if (!capture.read(first) || first.empty())
    return Error{path.string() + ": video has no decodable frame"};
  if (first.type() != CV_8UC3) return Error{path.string() + ": video frames are not 8-bit colour"};
  return std::unique_ptr<VideoSource>(
      new CaptureSource(std::move(capture), std::move(first), path.string(), fps, declared));
}

Result<std::unique_ptr<VideoSource>> open_camera(int index, double fps_hint) {
  cv::VideoCapture capture(index);
  if (!capture.isOpened()) return Error{"camera " + std::to_string(index) + ": cannot open"};
  double fps = capture.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) fps = fps_hint;
  cv::Mat first;
  if (!capture.read(first) || first.empty())
    return Error{"camera " + std::to_string(index) + ": gives no frames"};
  return std::unique_ptr<VideoSource>(new CaptureSource(
      std::move(capture), std::move(first), "camera " + std::to_string(index), fps, -1));
}

Result<std::unique_ptr<VideoSource>> open_image_folder(const fs::path& folder, double fps) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return Error{folder.string() + ": image folder not found"};
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    return Error{folder.string() + ": no images (png, jpg, jpeg, bmp) in the folder"};
  const cv::Mat first = cv::imread(files.front().string(), cv::IMREAD_COLOR);
  if (first.empty()) return Error{files.front().string() + ": cannot decode image (frame 0)"};
  return std::unique_ptr<VideoSource>(
      new ImageFolderSource(std::move(files), folder.string(), fps, first.size()));
}

PushedFrameSource::PushedFrameSource(cv::Size size, double fps, std::string name)
    : size_(size), fps_(fps), name_(std::move(name)) {}

Status PushedFrameSource::push(const cv::Mat& bgr, double time_s) {
  if (bgr.size() != size_ || bgr.type() != CV_8UC3)
    return Error{name_ + ": pushed frame is not " + std::to_string(size_.width) + "x" +
                 std::to_string(size_.height) + " BGR"};
  std::lock_guard lock(mutex_);
  if (closed_) return Error{name_ + ": push after close"};
  queue_.push_back({bgr.clone(), next_index_++, time_s});
  return Status::success();
}

void PushedFrameSource::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
}

Result<std::optional<Frame>> PushedFrameSource::next() {
  std::lock_guard lock(mutex_);
  if (queue_.empty()) return std::optional<Frame>{};
  Frame frame = std::move(queue_.front());
  queue_.pop_front();
  return std::optional<Frame>{std::move(frame)};
}

Result<std::vector<Frame>> read_all(VideoSource& source) {
  std::vector<Frame> frames;
  while (true) {
    auto frame = source.next();
    if (!frame) return frame.error();
    if (!frame->has_value()) break;
    frames.push_back(std::move(**frame));
  }
  return frames;
}

}  // namespace digfleet::perception
