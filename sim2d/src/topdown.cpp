#include "digfleet/sim2d/topdown.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "digfleet/synth/gesture.hpp"

namespace digfleet::sim2d {
namespace {

const cv::Scalar kWallColour{60, 60, 60};
const cv::Scalar kObstacleColour{90, 120, 160};
const cv::Scalar kPersonColour{40, 40, 200};
const cv::Scalar kTextColour{20, 20, 20};

cv::Scalar robot_colour(std::size_t index) {
  static const cv::Scalar palette[] = {{200, 120, 0},  {0, 160, 0},    {160, 0, 160},
                                       {0, 140, 220},  {120, 80, 40},  {200, 60, 120},
                                       {60, 160, 160}, {100, 100, 220}};
  return palette[index % std::size(palette)];
}

cv::Point to_point(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

void put_text(cv::Mat& image, const std::string& text, cv::Point at, double scale,
              const cv::Scalar& colour) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Point2d topdown_pixel(const MapDescription& map, const TopDownConfig& config, const Vec2& p) {
  return {config.margin_px + (p.x - map.min_corner.x) * config.pixels_per_m,
          config.margin_px + (map.max_corner.y - p.y) * config.pixels_per_m};
}

cv::Mat render_topdown(const World& world, const TopDownOverlay& overlay,
                       const TopDownConfig& config) {
  const MapDescription& map = world.map();
  const double s = config.pixels_per_m;
  const auto px = [&](const Vec2& p) { return to_point(topdown_pixel(map, config, p)); };
  const int width =
      static_cast<int>(std::ceil((map.max_corner.x - map.min_corner.x) * s)) + 2 * config.margin_px;
  const int height =
      static_cast<int>(std::ceil((map.max_corner.y - map.min_corner.y) * s)) + 2 * config.margin_px;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(235, 235, 235));
  cv::rectangle(image, px(map.min_corner), px(map.max_corner), {250, 250, 250}, cv::FILLED);
  cv::rectangle(image, px(map.min_corner), px(map.max_corner), kWallColour, 2);

  for (const Wall& w : map.walls) {
    const double dx = w.to.x - w.from.x, dy = w.to.y - w.from.y;
    const double length = std::hypot(dx, dy);
    const double ux = dx / length, uy = dy / length;
    const double half_t = 0.5 * w.thickness;
    const double half_l = 0.5 * length + half_t;
    const Vec2 c{0.5 * (w.from.x + w.to.x), 0.5 * (w.from.y + w.to.y)};
    std::vector<cv::Point> corners;
    for (const auto& [a, b] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}}) {
      corners.push_back(
          px({c.x + a * half_l * ux - b * half_t * uy, c.y + a * half_l * uy + b * half_t * ux}));
    }
    cv::fillConvexPoly(image, corners, kWallColour, cv::LINE_AA);
  }
  for (const PolygonObstacle& p : map.polygons) {
    std::vector<cv::Point> points;
    for (const Vec2& v : p.vertices) points.push_back(px(v));
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{points}, kObstacleColour, cv::LINE_AA);
  }
  for (const CircleObstacle& c : map.circles) {
    cv::circle(image, px(c.center), std::max(1, static_cast<int>(std::lround(c.radius * s))),
               kObstacleColour, cv::FILLED, cv::LINE_AA);
  }

  const std::vector<RobotId> robots = world.robots();
  const auto colour_of = [&](const std::string& name) {
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const Result<RobotState> r = world.robot(robots[i]);
      if (r && r->name == name) return robot_colour(i);
    }
    return cv::Scalar(120, 120, 120);
  };
  for (const TimedPath& path : overlay.paths) {
    std::vector<cv::Point> points;
    for (const PathPoint& p : path.points) points.push_back(px({p.pose.x, p.pose.y}));
    cv::polylines(image, points, false, colour_of(path.robot_id), 1, cv::LINE_AA);
  }
  for (const auto& [name, goal] : overlay.goals) {
    const cv::Point g = px({goal.x, goal.y});
    const cv::Scalar colour = colour_of(name);
    cv::drawMarker(image, g, colour, cv::MARKER_TILTED_CROSS, 14, 2, cv::LINE_AA);
    cv::arrowedLine(image, g,
                    px({goal.x + 0.5 * std::cos(goal.yaw), goal.y + 0.5 * std::sin(goal.yaw)}),
                    colour, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const Result<RobotState> r = world.robot(robots[i]);
    const Result<RobotConfig> c = world.robot_config(robots[i]);
    if (!r || !c) continue;
    const Vec2 p{r->pose.x, r->pose.y};
    const cv::Scalar colour = robot_colour(i);
    const int radius = std::max(2, static_cast<int>(std::lround(c->radius * s)));
    cv::circle(image, px(p), radius, colour, cv::FILLED, cv::LINE_AA);
    cv::line(image, px(p),
             px({p.x + c->radius * std::cos(r->pose.yaw), p.y + c->radius * std::sin(r->pose.yaw)}),
             {255, 255, 255}, 2, cv::LINE_AA);
    if (config.draw_names)
      put_text(image, r->name, px(p) + cv::Point(radius + 2, -radius), 0.4, colour);
  }
  for (const PersonId id : world.people()) {
    const Result<PersonState> person = world.person(id);
    if (!person) continue;
    const Vec2 p{person->pose.x, person->pose.y};
    const int radius = std::max(2, static_cast<int>(std::lround(0.22 * s)));
    cv::circle(image, px(p), radius, kPersonColour, cv::FILLED, cv::LINE_AA);
    cv::arrowedLine(
        image, px(p),
        px({p.x + 0.6 * std::cos(person->pose.yaw), p.y + 0.6 * std::sin(person->pose.yaw)}),
        kPersonColour, 2, cv::LINE_AA, 0, 0.3);
    std::string label = config.draw_names ? person->name + ": " : "";
    label += synth::gesture_name(person->gesture);
    put_text(image, label, px(p) + cv::Point(radius + 2, radius + 12), 0.45, kPersonColour);
  }

  if (!overlay.caption.empty()) put_text(image, overlay.caption, {8, 16}, 0.5, kTextColour);
  if (!overlay.tokens.empty()) {
    std::string line = "tokens:";
    for (const std::string& t : overlay.tokens) line += " " + t;
    put_text(image, line, {8, height - 8}, 0.5, kTextColour);
  }
  if (!overlay.inset.empty() && overlay.inset.type() == CV_8UC3) {
    const int inset_w = std::max(16, static_cast<int>(config.inset_width_fraction * width));
    const int inset_h =
        std::max(12, static_cast<int>(std::lround(
                         inset_w * static_cast<double>(overlay.inset.rows) / overlay.inset.cols)));
    if (inset_w + 4 < width && inset_h + 4 < height) {
      const cv::Rect roi(width - inset_w - 4, 4, inset_w, inset_h);
      cv::resize(overlay.inset, image(roi), roi.size(), 0, 0, cv::INTER_AREA);
      cv::rectangle(image, roi, {0, 0, 0}, 1);
      if (!overlay.inset_label.empty()) {
        put_text(image, overlay.inset_label, roi.tl() + cv::Point(4, 14), 0.45, {0, 0, 0});
      }
    }
  }
  return image;
}

struct TopDownRecorder::Impl {
  std::filesystem::path path;
  double fps = 10.0;
  bool video = false;
  int fourcc = 0;
  cv::VideoWriter writer;
  cv::Size size;
  int frames = 0;
};

TopDownRecorder::TopDownRecorder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TopDownRecorder::~TopDownRecorder() {
  close();
}
TopDownRecorder::TopDownRecorder(TopDownRecorder&&) noexcept = default;
TopDownRecorder& TopDownRecorder::operator=(TopDownRecorder&&) noexcept = default;

Result<TopDownRecorder> TopDownRecorder::open(const std::filesystem::path& path, double fps) {
  if (!(fps > 0)) return Error{path.string() + ": fps must be positive"};
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->fps = fps;
  const std::string ext = path.extension().string();
  if (ext == ".mp4") {
    impl->video = true;
    impl->fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else if (ext == ".avi") {
    impl->video = true;
    impl->fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) return Error{path.string() + ": cannot create the frame folder: " + ec.message()};
  }
  if (impl->video && path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  return TopDownRecorder(std::move(impl));
}

Status TopDownRecorder::write(const cv::Mat& frame) {
  Impl& r = *impl_;
  if (frame.empty() || frame.type() != CV_8UC3) {
    return Error{r.path.string() + ": frames must be non-empty 8-bit BGR images"};
  }
  if (r.frames == 0) {
    r.size = frame.size();
    if (r.video && !r.writer.open(r.path.string(), r.fourcc, r.fps, r.size)) {
      return Error{r.path.string() + ": OpenCV cannot open a video writer for this file"};
    }
  } else if (frame.size() != r.size) {
    return Error{r.path.string() + ": frame " + std::to_string(r.frames) +
                 " differs in size from the first"};
  }
  if (r.video) {
    r.writer.write(frame);
  } else {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06d.png", r.frames);
    if (!cv::imwrite((r.path / name).string(), frame)) {
      return Error{(r.path / name).string() + ": cannot write the PNG"};
    }
  }
  ++r.frames;
  return Status::success();
}

int TopDownRecorder::frames_written() const {
  return impl_ ? impl_->frames : 0;
}

void TopDownRecorder::close() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
}

}  // namespace digfleet::sim2d
