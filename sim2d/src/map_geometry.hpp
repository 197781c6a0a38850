#pragma once
// Private geometry of a MapDescription: signed distances to its elements (pure functions).

#include <cmath>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"

namespace digfleet::sim2d {

// Distance from p to segment ab (m).
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);
// Crossing-number test; points on the boundary may go either way.
bool point_in_polygon(const std::vector<Vec2>& polygon, const Vec2& p);

// A wall is a box along from -> to, extended by thickness / 2 past each end so that walls
// meeting at a corner close it: half length = |to - from| / 2 + thickness / 2 (m).
inline double wall_half_length(const Wall& w) {
  return 0.5 * std::hypot(w.to.x - w.from.x, w.to.y - w.from.y) + 0.5 * w.thickness;
}
// Signed distance from p to the wall's box (m, negative inside).
double wall_signed_distance(const Wall& w, const Vec2& p);

struct NearestElement {
  double distance = 0.0;  // m to the surface; negative inside the element or outside the bounds
  std::string element;    // "wall 'north'", "polygon 2", "circle 'pillar'", "the map bounds"
};
NearestElement nearest_element(const MapDescription& map, const Vec2& p);
// The distance of nearest_element() without naming the element (m).
double signed_clearance(const MapDescription& map, const Vec2& p);

}  // namespace digfleet::sim2d
