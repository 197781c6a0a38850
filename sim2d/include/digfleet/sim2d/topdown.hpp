#pragma once
// The top-down view: the map, robots with their heading, their paths and goals, people with the
// gesture each is making and the tokens recognized, and an inset of a chosen robot's camera.
// Writes PNG frames into a folder or a video (MJPG .avi or mp4v .mp4 through OpenCV).

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/path.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::sim2d {

struct TopDownConfig {
  double pixels_per_m = 30.0;  // scale
  int margin_px = 20;
  double inset_width_fraction = 0.3;  // inset width / view width
  bool draw_names = true;
};

// What the world does not know but the view shows.
struct TopDownOverlay {
  std::vector<TimedPath> paths;  // drawn in the robot's colour when robot_id names a robot
  std::vector<std::pair<std::string, Pose2D>> goals;  // robot name, goal pose
  std::vector<std::string> tokens;                    // recognized tokens, shown as a line
  std::string caption;                                // top-left text (scenario, time)
  cv::Mat inset;                                      // a robot camera frame (BGR), optional
  std::string inset_label;                            // e.g. "r1 camera"
};

// Draws one frame (CV_8UC3, BGR). The image size follows the map bounds and the scale.
cv::Mat render_topdown(const World& world, const TopDownOverlay& overlay,
                       const TopDownConfig& config = {});

// World metres to image pixels of the view (for tests and overlays).
cv::Point2d topdown_pixel(const MapDescription& map, const TopDownConfig& config, const Vec2& p);

// Writes frames: a path ending in .mp4 (mp4v) or .avi (MJPG) opens a video; any other path is
// a folder that receives frame_000000.png, ...
class TopDownRecorder {
 public:
  static Result<TopDownRecorder> open(const std::filesystem::path& path, double fps);
  ~TopDownRecorder();
  TopDownRecorder(TopDownRecorder&&) noexcept;
  TopDownRecorder& operator=(TopDownRecorder&&) noexcept;
  TopDownRecorder(const TopDownRecorder&) = delete;
  TopDownRecorder& operator=(const TopDownRecorder&) = delete;

  // Every frame must have the size of the first.
  Status write(const cv::Mat& frame);
  int frames_written() const;
  void close();

 private:
  struct Impl;
  explicit TopDownRecorder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::sim2d
