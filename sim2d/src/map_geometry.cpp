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

namespace {

enum class Kind { kBounds, kWall, kPolygon, kCircle };

struct NearestHit {
  double distance;
  Kind kind;
  std::size_t index;
};

// Distances only: the controller asks this per robot per step, so no names are built here.
NearestHit nearest_hit(const MapDescription& map, const Vec2& p) {
  Kind best_kind = Kind::kBounds;
  std::size_t best_index = 0;
  double best = std::min({p.x - map.min_corner.x, map.max_corner.x - p.x, p.y - map.min_corner.y,
                          map.max_corner.y - p.y});  // to the bounds, negative outside
  const auto consider = [&](double distance, Kind kind, std::size_t index) {
    if (distance < best) best = distance, best_kind = kind, best_index = index;
  };
  for (std::size_t i = 0; i < map.walls.size(); ++i) {
    consider(wall_signed_distance(map.walls[i], p), Kind::kWall, i);
  }
  for (std::size_t i = 0; i < map.polygons.size(); ++i) {
    const auto& v = map.polygons[i].vertices;
    if (v.size() < 3) continue;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < v.size(); ++k) {
      d = std::min(d, segment_distance(p, v[k], v[(k + 1) % v.size()]));
    }
    consider(point_in_polygon(v, p) ? -d : d, Kind::kPolygon, i);
  }
  for (std::size_t i = 0; i < map.circles.size(); ++i) {
    const CircleObstacle& c = map.circles[i];
    consider(std::hypot(p.x - c.center.x, p.y - c.center.y) - c.radius, Kind::kCircle, i);
  }
  return {best, best_kind, best_index};
}

}  // namespace

double signed_clearance(const MapDescription& map, const Vec2& p) {
  return nearest_hit(map, p).distance;
}

NearestElement nearest_element(const MapDescription& map, const Vec2& p) {
  using map_detail::element_name;
  const NearestHit hit = nearest_hit(map, p);
  const std::size_t i = hit.index;
  switch (hit.kind) {
    case Kind::kWall:
      return {hit.distance, element_name("wall", i, map.walls[i].name)};
    case Kind::kPolygon:
      return {hit.distance, element_name("polygon", i, map.polygons[i].name)};
    case Kind::kCircle:
      return {hit.distance, element_name("circle", i, map.circles[i].name)};
    case Kind::kBounds:
      break;
  }
  return {hit.distance, "the map bounds"};
}

}  // namespace digfleet::sim2d
