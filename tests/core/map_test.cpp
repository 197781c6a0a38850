#include "digfleet/core/map.hpp"

#include <gtest/gtest.h>

namespace digfleet {
namespace {

MapDescription room() {
  MapDescription map;
  map.name = "room";
  map.walls.push_back({"north", {0, 10}, {10, 10}, 0.2});
  map.polygons.push_back({"table", {{2, 2}, {4, 2}, {4, 3}, {2, 3}}});
  map.circles.push_back({"pillar", {6, 6}, 0.3});
  return map;
}

TEST(MapValidation, AcceptsAWellFormedMap) { EXPECT_TRUE(validate_map(room()).ok()); }

TEST(MapValidation, RejectsANegativeRadiusNamingTheCircle) {
  MapDescription map = room();
  map.circles[0].radius = -0.5;
  const Status status = validate_map(map);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            "map 'room': circle 'pillar': radius must be positive, is -0.500000");
}

TEST(MapValidation, RejectsAPolygonThatRepeatsItsFirstVertex) {
  MapDescription map = room();
  map.polygons[0].vertices.push_back({2, 2});
  const Status status = validate_map(map);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("polygon 'table': last vertex repeats the first"),
            std::string::npos);
}

TEST(MapValidation, RejectsAnOpenDegeneratePolygon) {
  MapDescription map = room();
  map.polygons[0].vertices = {{0, 0}, {1, 1}, {2, 2}};
  const Status status = validate_map(map);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("zero area"), std::string::npos);
}

TEST(MapValidation, RejectsASelfIntersectingPolygon) {
  MapDescription map = room();
  map.polygons[0].vertices = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};  // a bow tie
  const Status status = validate_map(map);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("edges 0 and 2 cross"), std::string::npos);
}

TEST(MapValidation, NamesUnnamedElementsByIndex) {
  MapDescription map = room();
  map.walls.push_back({"", {1, 1}, {1, 1}, 0.1});
  const Status status = validate_map(map);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message, "map 'room': wall 1: from and to are the same point");
}

TEST(MapValidation, RejectsEmptyBounds) {
  MapDescription map = room();
  map.max_corner = map.min_corner;
  EXPECT_FALSE(validate_map(map).ok());
}

}  // namespace
}  // namespace digfleet
