#include "digfleet/sim2d/map_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "map_geometry.hpp"

namespace digfleet::sim2d {
namespace {

// Parse failures carry their message up as an exception inside this file only; the public
// functions convert it once into an Error.
struct ParseFailure {
  std::string message;
};

class Parser {
 public:
  explicit Parser(std::string_view source) : source_(source) {}

  std::string at(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    std::string where = source_;
    if (mark.line >= 0) {
      where += ":";
      where += std::to_string(mark.line + 1);
      where += ":";
      where += std::to_string(mark.column + 1);
    }
    return where;
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& message) const {
    throw ParseFailure{at(node) + ": " + field + ": " + message};
  }

  void expect_map(const YAML::Node& node, const std::string& field,
                  const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, field, "expected a mapping");
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.contains(key)) fail(kv.first, field, "unknown field '" + key + "'");
    }
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node || !node.IsScalar()) fail(node, field, "expected a number");
    try {
      return node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node) return {};
    if (!node.IsScalar()) fail(node, field, "expected a string");
    return node.Scalar();
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& field,
                              std::size_t count) const {
    if (!node || !node.IsSequence() || node.size() != count) {
      fail(node, field, "expected a list of " + std::to_string(count) + " numbers");
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(number(node[i], field));
    return out;
  }

  Vec2 point(const YAML::Node& node, const std::string& field) const {
    const auto v = numbers(node, field, 2);
    return {v[0], v[1]};
  }

  const YAML::Node required(const YAML::Node& parent, const char* key,
                            const std::string& field) const {
    const YAML::Node node = parent[key];
    if (!node) fail(parent, field, std::string("missing field '") + key + "'");
    return node;
  }

  // Runs validate_map on a map holding only this element (so the message is validate_map's)
  // and reports it at the element's line with the field path.
  void validate_element(const MapDescription& single, const YAML::Node& node,
                        const std::string& field, const std::string& kind,
                        const std::string& name) const {
    const Status status = validate_map(single);
    if (status.ok()) return;
    const std::string prefix = "map: " + map_detail::element_name(kind, 0, name) + ": ";
    std::string message = status.error().message;
    if (message.starts_with(prefix)) message = message.substr(prefix.size());
    fail(node, name.empty() ? field : field + " ('" + name + "')", message);
  }

  MapFile parse(const YAML::Node& root) {
    MapFile out;
    MapDescription& map = out.map;
    expect_map(root, "map", {"name", "bounds", "walls", "polygons", "circles", "robots", "people"});
    map.name = text(root["name"], "name");
    const YAML::Node bounds = required(root, "bounds", "map");
    expect_map(bounds, "bounds", {"min", "max"});
    map.min_corner = point(required(bounds, "min", "bounds"), "bounds.min");
    map.max_corner = point(required(bounds, "max", "bounds"), "bounds.max");
    {
      MapDescription empty;
      empty.min_corner = map.min_corner;
      empty.max_corner = map.max_corner;
      if (const Status s = validate_map(empty); !s) {
        fail(bounds, "bounds", "max must be above min in x and y");
      }
    }
    MapDescription single;
    single.min_corner = map.min_corner;
    single.max_corner = map.max_corner;

    for_each_item(root["walls"], "walls", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "from", "to", "thickness"});
      Wall w;
      w.name = text(n["name"], field + ".name");
      w.from = point(required(n, "from", field), field + ".from");
      w.to = point(required(n, "to", field), field + ".to");
      if (n["thickness"]) w.thickness = number(n["thickness"], field + ".thickness");
      single.walls = {w};
      validate_element(single, n, field, "wall", w.name);
      single.walls.clear();
      map.walls.push_back(w);
    });
    for_each_item(root["polygons"], "polygons", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "vertices"});
      PolygonObstacle p;
      p.name = text(n["name"], field + ".name");
      const YAML::Node vertices = required(n, "vertices", field);
      if (!vertices.IsSequence()) fail(vertices, field + ".vertices", "expected a list of [x, y]");
      for (std::size_t i = 0; i < vertices.size(); ++i) {
        p.vertices.push_back(point(vertices[i], field + ".vertices[" + std::to_string(i) + "]"));
      }
      single.polygons = {p};
      validate_element(single, n, field, "polygon", p.name);
      single.polygons.clear();
      map.polygons.push_back(p);
    });
    for_each_item(root["circles"], "circles", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "center", "radius"});
      CircleObstacle c;
      c.name = text(n["name"], field + ".name");
      c.center = point(required(n, "center", field), field + ".center");
      c.radius = number(required(n, "radius", field), field + ".radius");
      single.circles = {c};
      validate_element(single, n, field, "circle", c.name);
      single.circles.clear();
      map.circles.push_back(c);
    });
    out.robots = placements(root["robots"], "robots", map, 0.3);
    out.people = placements(root["people"], "people", map, 0.25);
    return out;
  }

 private:
  template <typename F>
  void for_each_item(const YAML::Node& list, const std::string& field, F&& f) const {
    if (!list) return;
    if (!list.IsSequence()) fail(list, field, "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      f(list[i], field + "[" + std::to_string(i) + "]");
    }
  }

  std::vector<Placement2D> placements(const YAML::Node& list, const std::string& kind,
                                      const MapDescription& map, double default_radius) const {
    std::vector<Placement2D> out;
    std::set<std::string> names;
    for_each_item(list, kind, [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "pose", "radius"});
      Placement2D p;
      p.name = text(required(n, "name", field), field + ".name");
      if (p.name.empty()) fail(n, field + ".name", "must not be empty");
      if (!names.insert(p.name).second) fail(n, field + ".name", "duplicate '" + p.name + "'");
      const auto pose = numbers(required(n, "pose", field), field + ".pose", 3);
      p.pose = {pose[0], pose[1], pose[2]};
      p.radius = n["radius"] ? number(n["radius"], field + ".radius") : default_radius;
      p.line = n.Mark().line + 1;
      if (!(p.radius > 0.0) || !std::isfinite(p.radius)) {
        fail(n, field + ".radius", "must be positive, is " + std::to_string(p.radius));
      }
      const std::string what = (kind == "robots" ? "robot '" : "person '") + p.name + "'";
      if (const Status s = check_placement(map, {p.pose.x, p.pose.y}, p.radius, what); !s) {
        fail(n, field, s.error().message);
      }
      out.push_back(p);
    });
    return out;
  }

  std::string source_;
};

}  // namespace

Result<MapFile> parse_map_file(std::string_view yaml_text, std::string_view source) {
  try {
    const YAML::Node root = YAML::Load(std::string(yaml_text));
    Parser parser(source);
    return parser.parse(root);
  } catch (const ParseFailure& failure) {
    return Error{failure.message};
  } catch (const YAML::Exception& e) {
    return Error{std::string(source) + ":" + std::to_string(e.mark.line + 1) + ":" +
                 std::to_string(e.mark.column + 1) + ": " + e.msg};
  }
}

Result<MapFile> load_map_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open the map file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_map_file(text.str(), path.string());
}

Result<MapDescription> parse_map(std::string_view yaml_text, std::string_view source) {
  Result<MapFile> file = parse_map_file(yaml_text, source);
  if (!file) return file.error();
  return std::move(file.value().map);
}

Result<MapDescription> load_map(const std::filesystem::path& path) {
  Result<MapFile> file = load_map_file(path);
  if (!file) return file.error();
  return std::move(file.value().map);
}

double clearance(const MapDescription& map, const Vec2& point) {
  return signed_clearance(map, point);
}

Status check_placement(const MapDescription& map, const Vec2& position, double radius,
                       const std::string& what) {
  const NearestElement nearest = nearest_element(map, position);
  if (nearest.distance < radius) {
    const bool inside = nearest.distance < 0.0;
    std::ostringstream message;
    message.precision(3);
    const bool bounds = nearest.element == "the map bounds";
    message << what << " at (" << position.x << ", " << position.y << ") "
            << (bounds ? (inside ? "is outside " : "crosses ")
                       : (inside ? "is inside " : "overlaps "))
            << nearest.element << " (clearance " << nearest.distance << " m, footprint radius "
            << radius << " m)";
    return Error{message.str()};
  }
  return Status::success();
}

}  // namespace digfleet::sim2d
