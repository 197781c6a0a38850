#pragma once
// The map description shared by sim2d (Box2D static bodies) and the planner (clearance queries):
// a plain value type, top-down, in metres, x to the east and y to the north, angles in radians
// counter-clockwise from +x. Parsing it from YAML lives with the scenario loader; this header
// holds the value and its validation, a pure function, so that both consumers reject the same maps.

#include <cmath>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet {

struct Vec2 {
  double x = 0.0;  // m
  double y = 0.0;  // m
};

struct Pose2D {
  double x = 0.0;    // m
  double y = 0.0;    // m
  double yaw = 0.0;  // rad, counter-clockwise from +x
};

// A straight wall of some thickness between two end points. Doors are openings: leave a gap.
struct Wall {
  std::string name;        // optional, used in error messages ("wall 3" when empty)
  Vec2 from;               // m
  Vec2 to;                 // m
  double thickness = 0.1;  // m, > 0
};

// A simple (non-self-intersecting) closed polygon: furniture, shelves, pillars. The last vertex
// connects back to the first; do not repeat the first vertex at the end.
struct PolygonObstacle {
  std::string name;
  std::vector<Vec2> vertices;  // m, at least 3, either winding
};

struct CircleObstacle {
  std::string name;
  Vec2 center;          // m
  double radius = 0.0;  // m, > 0
};

struct MapDescription {
  std::string name;
  Vec2 min_corner{0.0, 0.0};    // m, the world's bounding box (outside it counts as blocked)
  Vec2 max_corner{20.0, 20.0};  // m
  std::vector<Wall> walls;
  std::vector<PolygonObstacle> polygons;
  std::vector<CircleObstacle> circles;
};

namespace map_detail {

inline std::string element_name(const std::string& kind, size_t index, const std::string& name) {
  return name.empty() ? kind + " " + std::to_string(index) : kind + " '" + name + "'";
}

inline bool finite(const Vec2& v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}

// Twice the signed area of the polygon (shoelace formula), m^2.
inline double twice_signed_area(const std::vector<Vec2>& v) {
  double sum = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    sum += a.x * b.y - b.x * a.y;
  }
  return sum;
}

inline double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Proper intersection of segments ab and cd (touching end points do not count).
inline bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(c, d, a);
  const double d2 = cross(c, d, b);
  const double d3 = cross(a, b, c);
  const double d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

}  // namespace map_detail

// Checks a map: finite coordinates, a non-empty bounding box, walls of positive length and
// thickness, polygons with at least 3 vertices, a non-zero area and no self-intersection (a
// polygon whose last vertex repeats the first is reported as not closed properly), circles with a
// positive radius. The error names the element ("polygon 'shelf-2': ...").
inline Status validate_map(const MapDescription& map) {
  using map_detail::element_name;
  const std::string where = map.name.empty() ? "map" : "map '" + map.name + "'";
  if (!map_detail::finite(map.min_corner) || !map_detail::finite(map.max_corner) ||
      map.max_corner.x <= map.min_corner.x || map.max_corner.y <= map.min_corner.y) {
    return Error{where + ": bounds: max_corner must be above min_corner in x and y"};
  }
  for (size_t i = 0; i < map.walls.size(); ++i) {
    const Wall& w = map.walls[i];
    const std::string name = where + ": " + element_name("wall", i, w.name);
    if (!map_detail::finite(w.from) || !map_detail::finite(w.to)) {
      return Error{name + ": coordinates must be finite"};
    }
    if (std::hypot(w.to.x - w.from.x, w.to.y - w.from.y) <= 1e-9) {
      return Error{name + ": from and to are the same point"};
    }
    if (!(w.thickness > 0.0) || !std::isfinite(w.thickness)) {
      return Error{name + ": thickness must be positive"};
    }
  }
  for (size_t i = 0; i < map.polygons.size(); ++i) {
    const PolygonObstacle& p = map.polygons[i];
    const std::string name = where + ": " + element_name("polygon", i, p.name);
    if (p.vertices.size() < 3) {
      return Error{name + ": needs at least 3 vertices, has " + std::to_string(p.vertices.size())};
    }
    for (const Vec2& v : p.vertices) {
      if (!map_detail::finite(v)) return Error{name + ": coordinates must be finite"};
    }
    const Vec2& first = p.vertices.front();
    const Vec2& last = p.vertices.back();
    if (std::hypot(first.x - last.x, first.y - last.y) <= 1e-9) {
      return Error{name + ": last vertex repeats the first (the polygon closes itself; drop it)"};
    }
    const size_t n = p.vertices.size();
    for (size_t a = 0; a < n; ++a) {
      for (size_t b = a + 1; b < n; ++b) {
        if (b == a + 1 || (a == 0 && b == n - 1)) continue;  // adjacent edges share a vertex
        if (map_detail::segments_cross(p.vertices[a], p.vertices[(a + 1) % n], p.vertices[b],
                                       p.vertices[(b + 1) % n])) {
          return Error{name + ": edges " + std::to_string(a) + " and " + std::to_string(b) +
                       " cross (self-intersecting polygon)"};
        }
      }
    }
    if (std::abs(map_detail::twice_signed_area(p.vertices)) <= 1e-9) {
      return Error{name + ": has zero area (open or degenerate polygon)"};
    }
  }
  for (size_t i = 0; i < map.circles.size(); ++i) {
    const CircleObstacle& c = map.circles[i];
    const std::string name = where + ": " + element_name("circle", i, c.name);
    if (!map_detail::finite(c.center)) return Error{name + ": center must be finite"};
    if (!(c.radius > 0.0) || !std::isfinite(c.radius)) {
      return Error{name + ": radius must be positive, is " + std::to_string(c.radius)};
    }
  }
  return Status::success();
}

}  // namespace digfleet
