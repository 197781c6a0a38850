#include "digfleet/planner/geometry.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace digfleet::planner {
namespace {

Eigen::Vector2d eig(Vec2 v) {
  return {v.x, v.y};
}

// Signed distance to the inside of the bounding box: positive inside, negative outside.
double box_clearance(const MapDescription& map, Vec2 p) {
  return std::min({p.x - map.min_corner.x, map.max_corner.x - p.x, p.y - map.min_corner.y,
                   map.max_corner.y - p.y});
}

struct Aabb {
  Vec2 lo;
  Vec2 hi;
};

Aabb wall_box(const Wall& w) {
  const double h = 0.5 * w.thickness;
  return {{std::min(w.from.x, w.to.x) - h, std::min(w.from.y, w.to.y) - h},
          {std::max(w.from.x, w.to.x) + h, std::max(w.from.y, w.to.y) + h}};
}

Aabb polygon_box(const std::vector<Vec2>& v) {
  Aabb box{v.front(), v.front()};
  for (const Vec2& p : v) {
    box.lo = {std::min(box.lo.x, p.x), std::min(box.lo.y, p.y)};
    box.hi = {std::max(box.hi.x, p.x), std::max(box.hi.y, p.y)};
  }
  return box;
}

}  // namespace

double segment_distance(Vec2 a, Vec2 b, Vec2 p) {
  const Eigen::Vector2d ab = eig(b) - eig(a);
  const Eigen::Vector2d ap = eig(p) - eig(a);
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp(ap.dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (ap - t * ab).norm();
}

double wall_signed_distance(const Wall& wall, Vec2 p) {
  // Box SDF in the wall's frame: u along the wall from its midpoint, v across it.
  const Eigen::Vector2d from = eig(wall.from);
  const Eigen::Vector2d to = eig(wall.to);
  const Eigen::Vector2d axis = (to - from).normalized();
  const Eigen::Vector2d rel = eig(p) - 0.5 * (from + to);
  const double u = std::abs(rel.dot(axis));
  const double v = std::abs(rel.x() * -axis.y() + rel.y() * axis.x());
  const Eigen::Vector2d d(u - 0.5 * (to - from).norm(), v - 0.5 * wall.thickness);
  const double outside = d.cwiseMax(0.0).norm();
  const double inside = std::min(std::max(d.x(), d.y()), 0.0);
  return outside + inside;
}

double polygon_signed_distance(const std::vector<Vec2>& v, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    best = std::min(best, segment_distance(v[j], v[i], p));
    // Crossing number: does the edge (j, i) cross the horizontal ray to the right of p?
    if ((v[i].y > p.y) != (v[j].y > p.y) &&
        p.x < (v[j].x - v[i].x) * (p.y - v[i].y) / (v[j].y - v[i].y) + v[i].x) {
      inside = !inside;
    }
  }
  return inside ? -best : best;
}

Result<MapGeometry> MapGeometry::build(const MapDescription& map, const GeometryConfig& config) {
  if (Status s = validate_map(map); !s) return s.error();
  if (!(config.resolution > 0.0) || !(config.field_cap > 0.0)) {
    return Error{"geometry config: resolution and field_cap must be positive"};
  }
  MapGeometry g;
  g.map_ = map;
  g.config_ = config;
  const double res = config.resolution;
  g.nx_ = static_cast<int>(std::ceil((map.max_corner.x - map.min_corner.x) / res)) + 1;
  g.ny_ = static_cast<int>(std::ceil((map.max_corner.y - map.min_corner.y) / res)) + 1;
  g.field_.assign(static_cast<size_t>(g.nx_) * g.ny_, static_cast<float>(config.field_cap));
  auto node = [&](int ix, int iy) {
    return Vec2{map.min_corner.x + ix * res, map.min_corner.y + iy * res};
  };
  for (int iy = 0; iy < g.ny_; ++iy) {
    for (int ix = 0; ix < g.nx_; ++ix) {
      float& f = g.field_[static_cast<size_t>(iy) * g.nx_ + ix];
      f = std::min(f, static_cast<float>(box_clearance(map, node(ix, iy))));
    }
  }
  // Each obstacle updates only the nodes within the cap of its bounding box.
  auto splat = [&](const Aabb& box, auto&& distance) {
    const double cap = config.field_cap;
    const int x0 =
        std::max(0, static_cast<int>(std::floor((box.lo.x - cap - map.min_corner.x) / res)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((box.lo.y - cap - map.min_corner.y) / res)));
    const int x1 =
        std::min(g.nx_ - 1, static_cast<int>(std::ceil((box.hi.x + cap - map.min_corner.x) / res)));
    const int y1 =
        std::min(g.ny_ - 1, static_cast<int>(std::ceil((box.hi.y + cap - map.min_corner.y) / res)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        float& f = g.field_[static_cast<size_t>(iy) * g.nx_ + ix];
        f = std::min(f, static_cast<float>(distance(node(ix, iy))));
      }
    }
  };
  for (const Wall& w : map.walls) {
    splat(wall_box(w), [&](Vec2 p) { return wall_signed_distance(w, p); });
  }
  for (const PolygonObstacle& poly : map.polygons) {
    splat(polygon_box(poly.vertices),
          [&](Vec2 p) { return polygon_signed_distance(poly.vertices, p); });
  }
  for (const CircleObstacle& c : map.circles) {
    const Aabb box{{c.center.x - c.radius, c.center.y - c.radius},
                   {c.center.x + c.radius, c.center.y + c.radius}};
    splat(box, [&](Vec2 p) { return std::hypot(p.x - c.center.x, p.y - c.center.y) - c.radius; });
  }
  return g;
}

double MapGeometry::clearance(Vec2 p) const {
  double best = box_clearance(map_, p);
  for (const Wall& w : map_.walls) best = std::min(best, wall_signed_distance(w, p));
  for (const PolygonObstacle& poly : map_.polygons) {
    best = std::min(best, polygon_signed_distance(poly.vertices, p));
  }
  for (const CircleObstacle& c : map_.circles) {
    best = std::min(best, std::hypot(p.x - c.center.x, p.y - c.center.y) - c.radius);
  }
  return best;
}

std::optional<std::pair<int, int>> MapGeometry::nearest_node(Vec2 p) const {
  const int ix = static_cast<int>(std::lround((p.x - map_.min_corner.x) / config_.resolution));
  const int iy = static_cast<int>(std::lround((p.y - map_.min_corner.y) / config_.resolution));
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return std::nullopt;
  return std::pair{ix, iy};
}

bool MapGeometry::is_free(Vec2 p, double radius) const {
  const auto n = nearest_node(p);
  if (!n) return false;  // outside the bounding box
  const double res = config_.resolution;
  const double dx = p.x - (map_.min_corner.x + n->first * res);
  const double dy = p.y - (map_.min_corner.y + n->second * res);
  const double slack = std::hypot(dx, dy) + 1e-6;  // the field is within float rounding
  const double v = node_value(n->first, n->second);
  if (v - slack >= radius) return true;
  if (v + slack < radius && v < config_.field_cap) return false;
  return clearance(p) >= radius;
}

bool MapGeometry::is_free(Vec2 p, double radius, const std::vector<DiscObstacle>& extra) const {
  for (const DiscObstacle& d : extra) {
    const double r = radius + d.radius;
    const double ex = p.x - d.center.x;
    const double ey = p.y - d.center.y;
    if (ex * ex + ey * ey < r * r) return false;
  }
  return is_free(p, radius);
}

double MapGeometry::safe_distance(Vec2 p, double radius,
                                  const std::vector<DiscObstacle>& extra) const {
  double disc = std::numeric_limits<double>::infinity();
  for (const DiscObstacle& d : extra) {
    disc = std::min(disc, std::hypot(p.x - d.center.x, p.y - d.center.y) - d.radius - radius);
  }
  const auto n = nearest_node(p);
  if (!n) return std::min(disc, clearance(p) - radius);
  const double res = config_.resolution;
  const double slack = std::hypot(p.x - (map_.min_corner.x + n->first * res),
                                  p.y - (map_.min_corner.y + n->second * res)) +
                       1e-6;
  const double bound = node_value(n->first, n->second) - slack - radius;
  return std::min(disc, bound > 0.0 ? bound : clearance(p) - radius);
}

bool MapGeometry::segment_free(Vec2 a, Vec2 b, double radius,
                               const std::vector<DiscObstacle>& extra, double min_step) const {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  double t = 0.0;
  while (true) {
    const double u = length > 0.0 ? std::min(t, length) / length : 0.0;
    const Vec2 p{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)};
    const double step = safe_distance(p, radius, extra);
    if (step < 0.0) return false;
    if (t >= length) return true;
    t += std::max(step, min_step);
  }
}

double MapGeometry::ray_cast(Vec2 origin, double yaw, double max_range, double radius) const {
  // Sphere tracing: the clearance minus the radius is a safe step along the ray.
  const Vec2 dir{std::cos(yaw), std::sin(yaw)};
  constexpr double kMinStep = 0.01;  // m
  double t = 0.0;
  while (t < max_range) {
    const Vec2 p{origin.x + t * dir.x, origin.y + t * dir.y};
    const double margin = clearance(p) - radius;
    if (margin < 0.0) return std::max(0.0, t - kMinStep);
    t += std::max(margin, kMinStep);
  }
  return max_range;
}

std::optional<Vec2> MapGeometry::nearest_free(Vec2 p, double radius, double max_shift) const {
  if (is_free(p, radius)) return p;
  const double res = config_.resolution;
  const int span = static_cast<int>(std::ceil(max_shift / res));
  const int cx = static_cast<int>(std::lround((p.x - map_.min_corner.x) / res));
  const int cy = static_cast<int>(std::lround((p.y - map_.min_corner.y) / res));
  std::optional<Vec2> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int iy = std::max(0, cy - span); iy <= std::min(ny_ - 1, cy + span); ++iy) {
    for (int ix = std::max(0, cx - span); ix <= std::min(nx_ - 1, cx + span); ++ix) {
      const Vec2 q{map_.min_corner.x + ix * res, map_.min_corner.y + iy * res};
      const double d = std::hypot(q.x - p.x, q.y - p.y);
      if (d > max_shift || d >= best_d) continue;
      if (clearance(q) >= radius + 1e-6) {
        best = q;
        best_d = d;
      }
    }
  }
  return best;
}

bool MapGeometry::connected(Vec2 a, Vec2 b, double radius,
                            const std::vector<DiscObstacle>& extra) const {
  const double r = radius - config_.resolution;
  std::vector<char> blocked(field_.size(), 0);
  for (size_t i = 0; i < field_.size(); ++i)
    blocked[i] = field_[i] < r && field_[i] < config_.field_cap ? 1 : 0;
  const double res = config_.resolution;
  for (const DiscObstacle& d : extra) {
    const double rr = d.radius + r;
    if (rr <= 0.0) continue;
    const int x0 =
        std::max(0, static_cast<int>(std::floor((d.center.x - rr - map_.min_corner.x) / res)));
    const int x1 =
        std::min(nx_ - 1, static_cast<int>(std::ceil((d.center.x + rr - map_.min_corner.x) / res)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((d.center.y - rr - map_.min_corner.y) / res)));
    const int y1 =
        std::min(ny_ - 1, static_cast<int>(std::ceil((d.center.y + rr - map_.min_corner.y) / res)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const double ex = map_.min_corner.x + ix * res - d.center.x;
        const double ey = map_.min_corner.y + iy * res - d.center.y;
        if (ex * ex + ey * ey < rr * rr) blocked[static_cast<size_t>(iy) * nx_ + ix] = 1;
      }
    }
  }
  // The free node nearest to each end (the ends themselves may sit between nodes).
  auto seed = [&](Vec2 p) -> std::optional<size_t> {
    const auto n = nearest_node(p);
    if (!n) return std::nullopt;
    std::optional<size_t> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int ix = n->first + dx;
        const int iy = n->second + dy;
        if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) continue;
        const size_t k = static_cast<size_t>(iy) * nx_ + ix;
        const double d =
            std::hypot(map_.min_corner.x + ix * res - p.x, map_.min_corner.y + iy * res - p.y);
        if (!blocked[k] && d < best_d) {
          best = k;
          best_d = d;
        }
      }
    }
    return best;
  };
  const auto from = seed(a);
  const auto to = seed(b);
  if (!from || !to) return false;
  std::vector<char> seen(field_.size(), 0);
  std::queue<size_t> open;
  open.push(*from);
  seen[*from] = 1;
  while (!open.empty()) {
    const size_t k = open.front();
    open.pop();
    if (k == *to) return true;
    const int ix = static_cast<int>(k % nx_);
    const int iy = static_cast<int>(k / nx_);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int jx = ix + dx;
        const int jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
        const size_t j = static_cast<size_t>(jy) * nx_ + jx;
        if (blocked[j] || seen[j]) continue;
        seen[j] = 1;
        open.push(j);
      }
    }
  }
  return false;
}

}  // namespace digfleet::planner
