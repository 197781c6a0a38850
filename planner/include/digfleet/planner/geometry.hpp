#pragma once
// Map geometry for planning: the exact signed clearance of a point to the map's obstacles and
// bounding box, a capped distance field on a grid that answers "is a disc of radius r free here"
// in O(1) away from obstacle boundaries, ray casts, the nearest free point and grid connectivity.
//
// Clearance is 1-Lipschitz, so a grid node at distance d from a query point bounds the exact
// clearance within +/- d: that bound decides most queries and the exact geometry decides the rest.

#include <memory>
#include <optional>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"

namespace digfleet::planner {

struct GeometryConfig {
  double resolution = 0.1;  // m, spacing of the distance-field grid nodes (> 0)
  double field_cap =
      2.0;  // m, the field stores min(clearance, cap): larger radii use exact geometry
};

// A disc obstacle added for one query (another robot parked or waiting), not part of the map.
struct DiscObstacle {
  Vec2 center;          // m
  double radius = 0.0;  // m
};

class MapGeometry {
 public:
  // Validates the map (validate_map) and the config, then builds the distance field.
  static Result<MapGeometry> build(const MapDescription& map, const GeometryConfig& config = {});

  // Exact signed distance from p to the nearest obstacle surface or the bounding box edge, m:
  // negative inside an obstacle or outside the box.
  double clearance(Vec2 p) const;

  // True when a disc of `radius` (m) centred at p touches no obstacle (clearance(p) >= radius).
  bool is_free(Vec2 p, double radius) const;
  // As is_free, and also clear of every extra disc (distance >= radius + disc radius).
  bool is_free(Vec2 p, double radius, const std::vector<DiscObstacle>& extra) const;

  // A safe step for sphere tracing: a value <= clearance(p) - radius (also against the extra
  // discs), from the grid's bound where that is positive, else exact.
  double safe_distance(Vec2 p, double radius, const std::vector<DiscObstacle>& extra = {}) const;

  // Whether a disc of `radius` sweeps the straight segment a-b without touching an obstacle or
  // an extra disc: sphere tracing in steps of safe_distance, at least `min_step` (m).
  bool segment_free(Vec2 a, Vec2 b, double radius, const std::vector<DiscObstacle>& extra = {},
                    double min_step = 0.005) const;

  // Distance (m) along the ray from `origin` in direction `yaw` (rad) to where a disc of
  // `radius` first touches an obstacle, or `max_range` when it never does. 0 when the origin
  // itself is blocked.
  double ray_cast(Vec2 origin, double yaw, double max_range, double radius) const;

  // The free point (disc of `radius`) nearest to p within `max_shift` (m), p itself when free,
  // or nothing. Precision: one grid resolution.
  std::optional<Vec2> nearest_free(Vec2 p, double radius, double max_shift) const;

  // Whether a disc of `radius` can move from a to b through free space, flood-filling the grid
  // 8-connected. Conservative towards "connected": nodes count as free at radius minus one
  // resolution, so a false answer means unreachable for certain (up to the extra discs).
  bool connected(Vec2 a, Vec2 b, double radius, const std::vector<DiscObstacle>& extra = {}) const;

  const MapDescription& description() const { return map_; }
  const GeometryConfig& config() const { return config_; }
  Vec2 min_corner() const { return map_.min_corner; }
  Vec2 max_corner() const { return map_.max_corner; }

 private:
  MapGeometry() = default;
  double node_value(int ix, int iy) const { return field_[static_cast<size_t>(iy) * nx_ + ix]; }
  std::optional<std::pair<int, int>> nearest_node(Vec2 p) const;

  MapDescription map_;
  GeometryConfig config_;
  int nx_ = 0;                // grid nodes along x
  int ny_ = 0;                // grid nodes along y
  std::vector<float> field_;  // min(clearance, cap) at node (ix, iy), row-major in y
};

// Signed distance from p to an oriented rectangle (a wall of its thickness), m. Pure.
double wall_signed_distance(const Wall& wall, Vec2 p);
// Signed distance from p to a simple polygon (negative inside), m. Pure.
double polygon_signed_distance(const std::vector<Vec2>& vertices, Vec2 p);
// Distance from p to segment ab, m. Pure.
double segment_distance(Vec2 a, Vec2 b, Vec2 p);

}  // namespace digfleet::planner
