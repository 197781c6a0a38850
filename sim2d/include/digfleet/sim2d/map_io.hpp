#pragma once
// Map files: the YAML form of digfleet::MapDescription plus the named start poses of robots and
// people, and the placement check that rejects a robot or person inside a wall or obstacle.
// The scenario loader reuses parse_map_file() for a scenario's `map:` section.
//
// Format (metres, radians; every section optional except bounds):
//   name: hospital-corridor
//   bounds: {min: [0, 0], max: [30, 12]}
//   walls:    [{name: north, from: [0, 12], to: [30, 12], thickness: 0.2}]
//   polygons: [{name: bed-1, vertices: [[2, 1], [4, 1], [4, 2], [2, 2]]}]
//   circles:  [{name: pillar, center: [10, 6], radius: 0.3}]
//   robots:   [{name: r1, pose: [2, 6, 0], radius: 0.3}]   # pose: x, y, yaw
//   people:   [{name: nurse, pose: [20, 6, 3.14]}]
// Errors read "FILE:LINE:COLUMN: FIELD (ELEMENT): what is wrong".

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"

namespace digfleet::sim2d {

// A named start pose of a robot or a person, with the radius of its footprint.
struct Placement2D {
  std::string name;
  Pose2D pose;          // m, m, rad
  double radius = 0.3;  // m, footprint radius used by the placement check
  int line = 0;         // 1-based line in the source (0: not from a file)
};

struct MapFile {
  MapDescription map;
  std::vector<Placement2D> robots;
  std::vector<Placement2D> people;
};

// Parses map YAML text; `source` names it in errors (a file name). Validates every element
// (digfleet::validate_map rules), rejects unknown fields, and rejects robots and people placed
// inside a wall or obstacle or outside the bounds.
Result<MapFile> parse_map_file(std::string_view yaml_text, std::string_view source);
Result<MapFile> load_map_file(const std::filesystem::path& path);

// The map part alone.
Result<MapDescription> parse_map(std::string_view yaml_text, std::string_view source);
Result<MapDescription> load_map(const std::filesystem::path& path);

// Distance from a point to the nearest wall surface, obstacle surface or bound (m); negative
// when the point is inside a wall, polygon or circle or outside the bounds. Pure.
double clearance(const MapDescription& map, const Vec2& point);

// Checks that a disk of `radius` at `pose` lies inside the bounds and overlaps no wall, polygon
// or circle; the error names `what` and the element it overlaps.
Status check_placement(const MapDescription& map, const Vec2& position, double radius,
                       const std::string& what);

}  // namespace digfleet::sim2d
