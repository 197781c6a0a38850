#include "mjpeg_avi.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>

namespace digfleet::synth {

Result<std::unique_ptr<MjpegAviWriter>> MjpegAviWriter::open(const std::filesystem::path& path,
                                                             int width_px, int height_px,
                                                             double fps, int jpeg_quality) {
  std::unique_ptr<MjpegAviWriter> w(new MjpegAviWriter());
  w->path_ = path;
  w->width_ = width_px, w->height_ = height_px, w->fps_ = fps, w->quality_ = jpeg_quality;
  w->out_.open(path, std::ios::binary | std::ios::trunc);
  if (!w->out_) return Error{path.string() + ": cannot open for writing"};
  // Frame rate as rate / scale: exact for integer rates, to 1/1000 otherwise.
  const bool integer_rate = std::abs(fps - std::round(fps)) < 1e-9;
  const std::uint32_t scale = integer_rate ? 1 : 1000;
  const auto rate = static_cast<std::uint32_t>(std::lround(fps * scale));
  w->put_fourcc("RIFF");
  w->riff_size_at_ = w->out_.tellp();
  w->put_u32(0);
  w->put_fourcc("AVI ");
  w->put_fourcc("LIST");
  w->put_u32(4 + 8 + 56 + 8 + 4 + 8 + 56 + 8 + 40);
  w->put_fourcc("hdrl");
  w->put_fourcc("avih");
  w->put_u32(56);
  w->put_u32(static_cast<std::uint32_t>(std::lround(1e6 / fps)));  // microseconds per frame
  w->put_u32(0);                                                   // max bytes per second
  w->put_u32(0);                                                   // padding granularity
  w->put_u32(0x10);                                                // AVIF_HASINDEX
  w->total_frames_at_ = w->out_.tellp();
  w->put_u32(0);  // total frames, patched
  w->put_u32(0);  // initial frames
  w->put_u32(1);  // streams
  w->put_u32(0);  // suggested buffer size
  w->put_u32(static_cast<std::uint32_t>(width_px));
  w->put_u32(static_cast<std::uint32_t>(height_px));
  for (int i = 0; i < 4; ++i) w->put_u32(0);
  w->put_fourcc("LIST");
  w->put_u32(4 + 8 + 56 + 8 + 40);
  w->put_fourcc("strl");
  w->put_fourcc("strh");
  w->put_u32(56);
  w->put_fourcc("vids");
  w->put_fourcc("MJPG");
  w->put_u32(0);  // flags
  w->put_u16(0);  // priority
  w->put_u16(0);  // language
  w->put_u32(0);  // initial frames
  w->put_u32(scale);
  w->put_u32(rate);
  w->put_u32(0);  // start
  w->length_at_ = w->out_.tellp();
  w->put_u32(0);           // length in frames, patched
  w->put_u32(0);           // suggested buffer size
  w->put_u32(0xFFFFFFFF);  // quality: default
  w->put_u32(0);           // sample size: variable
  w->put_u16(0);
  w->put_u16(0);
  w->put_u16(static_cast<std::uint16_t>(width_px));
  w->put_u16(static_cast<std::uint16_t>(height_px));
  w->put_fourcc("strf");
  w->put_u32(40);  // BITMAPINFOHEADER
  w->put_u32(40);
  w->put_u32(static_cast<std::uint32_t>(width_px));
  w->put_u32(static_cast<std::uint32_t>(height_px));
  w->put_u16(1);   // planes
  w->put_u16(24);  // bit count
  w->put_fourcc("MJPG");
  w->put_u32(static_cast<std::uint32_t>(width_px * height_px * 3));
  for (int i = 0; i < 4; ++i) w->put_u32(0);
  w->put_fourcc("LIST");
  w->movi_size_at_ = w->out_.tellp();
  w->put_u32(0);
  w->movi_start_ = w->out_.tellp();
  w->put_fourcc("movi");
  if (!w->out_) return Error{path.string() + ": write failed"};
  return w;
}

MjpegAviWriter::~MjpegAviWriter() {
  (void)close();
}

void MjpegAviWriter::put_u32(std::uint32_t v) {
  const char b[4] = {static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 24)};
  out_.write(b, 4);
}
void MjpegAviWriter::put_u16(std::uint16_t v) {
  const char b[2] = {static_cast<char>(v), static_cast<char>(v >> 8)};
  out_.write(b, 2);
}
void MjpegAviWriter::put_fourcc(const char* f) {
  out_.write(f, 4);
}
void MjpegAviWriter::patch_u32(std::streampos at, std::uint32_t v) {
  const std::streampos end = out_.tellp();
  out_.seekp(at);
  put_u32(v);
  out_.seekp(end);
}

Status MjpegAviWriter::write(const cv::Mat& bgr) {
  if (closed_) return Error{path_.string() + ": write after close"};
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    return Error{path_.string() + ": frame is not " + std::to_string(width_) + "x" +
                 std::to_string(height_) + " BGR"};
  }
  if (!cv::imencode(".jpg", bgr, buffer_, {cv::IMWRITE_JPEG_QUALITY, quality_})) {
    return Error{path_.string() + ": JPEG encoding failed"};
  }
  const auto size = static_cast<std::uint32_t>(buffer_.size());
  index_.push_back({static_cast<std::uint32_t>(out_.tellp() - movi_start_), size});
  put_fourcc("00dc");
  put_u32(size);
  out_.write(reinterpret_cast<const char*>(buffer_.data()), size);
  if (size % 2 == 1) out_.put(0);  // chunks are word aligned
  max_frame_bytes_ = std::max(max_frame_bytes_, size);
  if (!out_) return Error{path_.string() + ": write failed"};
  return Status::success();
}

Status MjpegAviWriter::close() {
  if (closed_) return Status::success();
  closed_ = true;
  const std::streampos movi_end = out_.tellp();
  patch_u32(movi_size_at_, static_cast<std::uint32_t>(movi_end - movi_start_));
  put_fourcc("idx1");
  put_u32(static_cast<std::uint32_t>(index_.size() * 16));
  for (const auto& [offset, size] : index_) {
    put_fourcc("00dc");
    put_u32(0x10);  // AVIIF_KEYFRAME
    put_u32(offset);
    put_u32(size);
  }
  const std::streampos end = out_.tellp();
  patch_u32(riff_size_at_, static_cast<std::uint32_t>(end) - 8);
  patch_u32(total_frames_at_, static_cast<std::uint32_t>(index_.size()));
  patch_u32(length_at_, static_cast<std::uint32_t>(index_.size()));
  out_.close();
  if (out_.fail()) return Error{path_.string() + ": write failed"};
  return Status::success();
}

}  // namespace digfleet::synth
