#pragma once
// An MJPEG-in-AVI writer (private to digfleet_synth): frames JPEG-encoded by libjpeg-turbo through
// cv::imencode, at a quality we control, in a RIFF AVI with an idx1 index that OpenCV (and every
// common player) decodes. OpenCV's own MJPEG writer ignores the quality property on Debian 12's
// 4.6 and is slower; the FFmpeg backend picks its own bitrate.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet::synth {

class MjpegAviWriter {
 public:
  static Result<std::unique_ptr<MjpegAviWriter>> open(const std::filesystem::path& path,
                                                      int width_px, int height_px, double fps,
                                                      int jpeg_quality);
  ~MjpegAviWriter();  // finishes the file if close() was not called
  MjpegAviWriter(const MjpegAviWriter&) = delete;
  MjpegAviWriter& operator=(const MjpegAviWriter&) = delete;

  Status write(const cv::Mat& bgr);  // CV_8UC3 of the opened size
  Status close();                    // writes the index and the sizes; idempotent

 private:
  MjpegAviWriter() = default;
  void put_u32(std::uint32_t v);
  void put_u16(std::uint16_t v);
  void put_fourcc(const char* f);
  void patch_u32(std::streampos at, std::uint32_t v);

  std::filesystem::path path_;
  std::ofstream out_;
  int width_ = 0, height_ = 0, quality_ = 90;
  double fps_ = 21;
  std::streampos riff_size_at_, total_frames_at_, length_at_, movi_size_at_, movi_start_;
  std::uint32_t max_frame_bytes_ = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> index_;  // offset from 'movi', size
  std::vector<std::uint8_t> buffer_;
  bool closed_ = false;
};

}  // namespace digfleet::synth
