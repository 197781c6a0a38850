#include "map_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace digfleet::sim2d {

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

bool point_in_polygon(const std::vector<Vec2>& polygon, const Vec2& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

double wall_signed_distance(const Wall& w, const Vec2& p) {
  const double dx = w.to.x - w.from.x, dy = w.to.y - w.from.y;
  const double length = std::hypot(dx, dy);
  const double ux = dx / length, uy = dy / length;
  const double cx = 0.5 * (w.from.x + w.to.x), cy = 0.5 * (w.from.y + w.to.y);
  // In the wall frame: u along the wall, v across it.
  const double u = std::abs((p.x - cx) * ux + (p.y - cy) * uy) - wall_half_length(w);
  const double v = std::abs(-(p.x - cx) * uy + (p.y - cy) * ux) - 0.5 * w.thickness;
  // Signed distance to a box: outside, the Euclidean distance; inside, minus the nearest side.
  const double outside = std::hypot(std::max(u, 0.0), std::max(v, 0.0));
  return outside > 0.0 ? outside : std::max(u, v);
}

NearestElement nearest_element(const MapDescription& map, const Vec2& p) {
  using map_detail::element_name;
  NearestElement best{std::numeric_limits<double>::infinity(), "nothing"};
  const auto consider = [&](double distance, const std::string& name) {
    if (distance < best.distance) best = {distance, name};
  };
  // Bounds: distance to the nearest side, negative outside.
  const double inside_bounds = std::min({p.x - map.min_corner.x, map.max_corner.x - p.x,
                                         p.y - map.min_corner.y, map.max_corner.y - p.y});
  consider(inside_bounds, "the map bounds");
  for (std::size_t i = 0; i < map.walls.size(); ++i) {
    const Wall& w = map.walls[i];
    consider(wall_signed_distance(w, p), element_name("wall", i, w.name));
  }
  for (std::size_t i = 0; i < map.polygons.size(); ++i) {
    const auto& v = map.polygons[i].vertices;
    if (v.size() < 3) continue;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < v.size(); ++k) {
      d = std::min(d, segment_distance(p, v[k], v[(k + 1) % v.size()]));
    }
    consider(point_in_polygon(v, p) ? -d : d, element_name("polygon", i, map.polygons[i].name));
  }
  for (std::size_t i = 0; i < map.circles.size(); ++i) {
    const CircleObstacle& c = map.circles[i];
    consider(std::hypot(p.x - c.center.x, p.y - c.center.y) - c.radius,
             element_name("circle", i, c.name));
  }
  return best;
}

}  // namespace digfleet::sim2d
