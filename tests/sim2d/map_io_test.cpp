#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "digfleet/sim2d/map_io.hpp"

namespace digfleet::sim2d {
namespace {

constexpr const char* kGoodMap = R"(name: ward
bounds: {min: [0, 0], max: [20, 10]}
walls:
  - {name: divider, from: [10, 0], to: [10, 6], thickness: 0.2}
polygons:
  - {name: bed, vertices: [[2, 1], [4, 1], [4, 2], [2, 2]]}
circles:
  - {name: pillar, center: [15, 5], radius: 0.3}
robots:
  - {name: r1, pose: [1, 5, 0]}
people:
  - {name: nurse, pose: [18, 8, 3.14]}
)";

TEST(MapIo, ParsesEveryElementOfAWellFormedMap) {
  const Result<MapFile> file = parse_map_file(kGoodMap, "ward.yaml");
  ASSERT_TRUE(file.ok()) << file.error().message;
  const MapDescription& map = file->map;
  EXPECT_EQ(map.name, "ward");
  EXPECT_DOUBLE_EQ(map.max_corner.x, 20.0);
  ASSERT_EQ(map.walls.size(), 1u);
  EXPECT_EQ(map.walls[0].name, "divider");
  EXPECT_DOUBLE_EQ(map.walls[0].thickness, 0.2);
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].vertices.size(), 4u);
  ASSERT_EQ(map.circles.size(), 1u);
  EXPECT_DOUBLE_EQ(map.circles[0].radius, 0.3);
  ASSERT_EQ(file->robots.size(), 1u);
  EXPECT_EQ(file->robots[0].name, "r1");
  EXPECT_EQ(file->robots[0].line, 10);
  ASSERT_EQ(file->people.size(), 1u);
  EXPECT_DOUBLE_EQ(file->people[0].pose.yaw, 3.14);
}

struct MalformedCase {
  const char* what;
  std::string yaml;
  std::string error;  // the exact message
};

class MalformedMap : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedMap, IsRejectedWithTheElementNamed) {
  const Result<MapDescription> map = parse_map(GetParam().yaml, "bad.yaml");
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.error().message, GetParam().error);
}

const std::string kBounds = "bounds: {min: [0, 0], max: [10, 10]}\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, MalformedMap,
    ::testing::Values(
        MalformedCase{"open_polygon",
                      kBounds + "polygons:\n  - {name: shelf, vertices: [[1, 1], [3, 1]]}\n",
                      "bad.yaml:3:5: polygons[0] ('shelf'): needs at least 3 vertices, has 2"},
        MalformedCase{"polygon_repeating_its_first_vertex",
                      kBounds + "polygons:\n  - vertices: [[1, 1], [3, 1], [3, 3], [1, 1]]\n",
                      "bad.yaml:3:5: polygons[0]: last vertex repeats the first (the polygon "
                      "closes itself; drop it)"},
        MalformedCase{"negative_radius",
                      kBounds + "circles:\n  - {name: pillar, center: [5, 5], radius: -0.5}\n",
                      "bad.yaml:3:5: circles[0] ('pillar'): radius must be positive, is -0.500000"},
        MalformedCase{"robot_inside_a_wall",
                      kBounds +
                          "walls:\n  - {name: north, from: [0, 8], to: [10, 8], thickness: 0.4}\n"
                          "robots:\n  - {name: r1, pose: [5, 8.1, 0]}\n",
                      "bad.yaml:5:5: robots[0]: robot 'r1' at (5, 8.1) is inside wall 'north' "
                      "(clearance -0.1 m, footprint radius 0.3 m)"},
        MalformedCase{"robot_overlapping_a_circle",
                      kBounds + "circles:\n  - {name: bin, center: [5, 5], radius: 0.5}\n"
                                "robots:\n  - {name: r2, pose: [5.6, 5, 0], radius: 0.3}\n",
                      "bad.yaml:5:5: robots[0]: robot 'r2' at (5.6, 5) overlaps circle 'bin' "
                      "(clearance 0.1 m, footprint radius 0.3 m)"},
        MalformedCase{"robot_outside_the_bounds",
                      kBounds + "robots:\n  - {name: r3, pose: [12, 5, 0]}\n",
                      "bad.yaml:3:5: robots[0]: robot 'r3' at (12, 5) is outside the map bounds "
                      "(clearance -2 m, footprint radius 0.3 m)"},
        MalformedCase{"zero_length_wall", kBounds + "walls:\n  - {from: [1, 1], to: [1, 1]}\n",
                      "bad.yaml:3:5: walls[0]: from and to are the same point"},
        MalformedCase{"unknown_field",
                      kBounds + "circles:\n  - {center: [5, 5], radius: 1, colour: red}\n",
                      "bad.yaml:3:33: circles[0]: unknown field 'colour'"},
        MalformedCase{"not_a_number", kBounds + "circles:\n  - {center: [5, five], radius: 1}\n",
                      "bad.yaml:3:18: circles[0].center: expected a number, got 'five'"},
        MalformedCase{"missing_bounds", "name: x\n", "bad.yaml:1:1: map: missing field 'bounds'"},
        MalformedCase{"inverted_bounds", "bounds: {min: [5, 0], max: [1, 10]}\n",
                      "bad.yaml:1:9: bounds: max must be above min in x and y"},
        MalformedCase{"yaml_syntax_error", "bounds: {min: [0, 0]\n",
                      "bad.yaml:2:1: end of map flow not found"}),
    [](const ::testing::TestParamInfo<MalformedCase>& info) { return info.param.what; });

TEST(MapIo, ClearanceIsSignedDistanceToTheNearestSurface) {
  MapDescription map;
  map.min_corner = {0, 0};
  map.max_corner = {10, 10};
  map.circles.push_back({"c", {5, 5}, 1.0});
  map.walls.push_back({"w", {0, 8}, {10, 8}, 0.2});
  EXPECT_NEAR(clearance(map, {5, 3}), 1.0, 1e-12);    // to the circle
  EXPECT_NEAR(clearance(map, {5, 5}), -1.0, 1e-12);   // its centre
  EXPECT_NEAR(clearance(map, {2, 7.5}), 0.4, 1e-12);  // to the wall's face at y = 7.9
  EXPECT_NEAR(clearance(map, {2, 8.0}), -0.1, 1e-12);
  EXPECT_NEAR(clearance(map, {0.5, 2}), 0.5, 1e-12);  // to the bounds
}

TEST(MapIo, ExampleMapsLoad) {
  int maps = 0;
  for (const auto& entry : std::filesystem::directory_iterator(DIGFLEET_SIM2D_MAPS_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    const Result<MapFile> file = load_map_file(entry.path());
    EXPECT_TRUE(file.ok()) << (file.ok() ? "" : file.error().message);
    if (file.ok()) {
      EXPECT_FALSE(file->robots.empty()) << entry.path();
    }
    ++maps;
  }
  EXPECT_GE(maps, 3);
}

TEST(MapIo, MissingFileNamesThePath) {
  const Result<MapDescription> map = load_map("/nonexistent/map.yaml");
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.error().message, "/nonexistent/map.yaml: cannot open the map file");
}

}  // namespace
}  // namespace digfleet::sim2d
