#pragma once
// Video sources behind one interface: a video file (anything OpenCV decodes), a camera index, a
// folder of images, and frames pushed by the simulator. Each reports its frame rate and size.
// A corrupt, truncated or empty input gives an error naming the frame where it failed.

#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "digfleet/core/result.hpp"

namespace digfleet::perception {

struct Frame {
  cv::Mat image;      // CV_8UC3, BGR
  int index = 0;      // 0-based frame number in the source
  double time_s = 0;  // index / fps, or the pusher's time
};

class VideoSource {
 public:
  VideoSource() = default;
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;
  virtual ~VideoSource() = default;

  // The next frame; std::nullopt at the normal end of the stream; an Error for a corrupt or
  // truncated input (the message names the source and the frame).
  virtual Result<std::optional<Frame>> next() = 0;
  virtual double fps() const = 0;
  virtual cv::Size size() const = 0;
  virtual std::string name() const = 0;
};

// A video file. Fails at open for a missing, empty or undecodable file; fails at next() when
// the file ends before the frame count its container declares (truncated).
Result<std::unique_ptr<VideoSource>> open_video_file(const std::filesystem::path& path);
// A camera by index (V4L2 on Linux).
Result<std::unique_ptr<VideoSource>> open_camera(int index, double fps_hint = 21.0);
// The images of a folder in name order (png, jpg, jpeg, bmp), at a given frame rate.
Result<std::unique_ptr<VideoSource>> open_image_folder(const std::filesystem::path& folder,
                                                       double fps = 21.0);

// Frames pushed by another component (the simulator's robot camera). Thread-safe; next() returns
// std::nullopt when no frame is waiting, and after close() once drained.
class PushedFrameSource final : public VideoSource {
 public:
  PushedFrameSource(cv::Size size, double fps, std::string name = "pushed");
  Status push(const cv::Mat& bgr, double time_s);
  void close();
  Result<std::optional<Frame>> next() override;
  double fps() const override { return fps_; }
  cv::Size size() const override { return size_; }
  std::string name() const override { return name_; }

 private:
  cv::Size size_;
  double fps_;
  std::string name_;
  std::mutex mutex_;
  std::deque<Frame> queue_;
  int next_index_ = 0;
  bool closed_ = false;
};

// Reads every frame of a source (a whole clip); the error of the first failing frame otherwise.
Result<std::vector<Frame>> read_all(VideoSource& source);

}  // namespace digfleet::perception
