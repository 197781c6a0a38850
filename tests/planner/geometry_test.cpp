#include <gtest/gtest.h>

#include <cmath>

#include "digfleet/planner/geometry.hpp"
#include "digfleet/planner/sample_maps.hpp"

namespace digfleet::planner {
namespace {

MapGeometry build(const MapDescription& map) {
  auto g = MapGeometry::build(map);
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
  return std::move(g).value();
}

MapDescription box_with_wall() {
  MapDescription m;
  m.min_corner = {0.0, 0.0};
  m.max_corner = {10.0, 10.0};
  m.walls.push_back({"w", {5.0, 2.0}, {5.0, 8.0}, 0.2});
  m.polygons.push_back({"sq", {{1.0, 1.0}, {2.0, 1.0}, {2.0, 2.0}, {1.0, 2.0}}});
  m.circles.push_back({"c", {8.0, 8.0}, 0.5});
  return m;
}

TEST(Geometry, WallDistanceIsTheRectangleSignedDistance) {
  const Wall w{"w", {0.0, 0.0}, {4.0, 0.0}, 0.2};
  EXPECT_NEAR(wall_signed_distance(w, {2.0, 1.0}), 0.9, 1e-12);   // beside the face
  EXPECT_NEAR(wall_signed_distance(w, {2.0, 0.0}), -0.1, 1e-12);  // inside: half thickness
  EXPECT_NEAR(wall_signed_distance(w, {7.0, 4.1}), 5.0, 1e-12);   // past the end: 3-4-5 corner
}

TEST(Geometry, PolygonDistanceIsNegativeInside) {
  const std::vector<Vec2> sq{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_NEAR(polygon_signed_distance(sq, {1.0, 1.0}), -1.0, 1e-12);
  EXPECT_NEAR(polygon_signed_distance(sq, {3.0, 1.0}), 1.0, 1e-12);
  EXPECT_NEAR(polygon_signed_distance(sq, {5.0, 6.0}), 5.0, 1e-12);
}

TEST(Geometry, ClearanceIsTheNearestOfObstaclesAndBounds) {
  const MapGeometry g = build(box_with_wall());
  EXPECT_NEAR(g.clearance({4.0, 5.0}), 0.9, 1e-12);   // wall face at x = 4.9
  EXPECT_NEAR(g.clearance({0.3, 5.0}), 0.3, 1e-12);   // bounding box edge
  EXPECT_NEAR(g.clearance({8.0, 9.0}), 0.5, 1e-12);   // circle
  EXPECT_NEAR(g.clearance({1.5, 1.5}), -0.5, 1e-12);  // inside the square
  EXPECT_LT(g.clearance({-1.0, 5.0}), 0.0);           // outside the bounds is blocked
}

TEST(Geometry, GridAnswersMatchExactClearanceEverywhere) {
  const MapGeometry g = build(box_with_wall());
  for (double x = 0.013; x < 10.0; x += 0.097) {
    for (double y = 0.011; y < 10.0; y += 0.093) {
      for (double r : {0.1, 0.3, 2.5}) {
        ASSERT_EQ(g.is_free({x, y}, r), g.clearance({x, y}) >= r) << x << ", " << y << ", " << r;
      }
    }
  }
}

TEST(Geometry, ExtraDiscsBlockTheirFootprint) {
  const MapGeometry g = build(box_with_wall());
  const std::vector<DiscObstacle> robots{{{3.0, 5.0}, 0.3}};
  EXPECT_FALSE(g.is_free({3.5, 5.0}, 0.3, robots));  // 0.5 m apart < 0.6 m
  EXPECT_TRUE(g.is_free({3.0, 5.7}, 0.3, robots));   // 0.7 m apart
}

TEST(Geometry, SegmentThroughWallIsBlockedAndBesideItIsFree) {
  const MapGeometry g = build(box_with_wall());
  EXPECT_FALSE(g.segment_free({3.0, 5.0}, {7.0, 5.0}, 0.3));
  EXPECT_TRUE(g.segment_free({3.0, 9.0}, {7.0, 9.0}, 0.3));
  EXPECT_FALSE(g.segment_free({3.0, 8.25}, {7.0, 8.25}, 0.3));  // wall end y = 8 is 0.25 away
  EXPECT_TRUE(g.segment_free({3.0, 8.35}, {7.0, 8.35}, 0.3));   // 0.35 away
}

TEST(Geometry, RayStopsWhereTheFootprintTouches) {
  const MapGeometry g = build(box_with_wall());
  // From (1, 5) along +x the wall face is at x = 4.9: a 0.3 m disc stops at x = 4.6.
  EXPECT_NEAR(g.ray_cast({1.0, 5.0}, 0.0, 30.0, 0.3), 3.6, 0.011);
  EXPECT_NEAR(g.ray_cast({6.0, 5.0}, 0.0, 2.0, 0.3), 2.0, 1e-12);  // max range first
}

TEST(Geometry, NearestFreeMovesOutOfAWall) {
  const MapGeometry g = build(box_with_wall());
  const auto p = g.nearest_free({5.0, 5.0}, 0.3, 1.0);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(std::abs(p->x - 5.0), 0.4, 0.1 + 1e-9);  // face at 0.1 + radius 0.3, grid 0.1 m
  EXPECT_GE(g.clearance(*p), 0.3);
  EXPECT_FALSE(g.nearest_free({5.0, 5.0}, 0.3, 0.2).has_value());
}

TEST(Geometry, ClosedRoomIsNotConnectedAndOpenDoorIs) {
  const MapGeometry closed = build(closed_room_map());
  const MapGeometry open = build(doorway_map(1.0));
  EXPECT_FALSE(closed.connected({5.0, 5.0}, {15.0, 5.0}, 0.3));
  EXPECT_TRUE(open.connected({5.0, 5.0}, {15.0, 5.0}, 0.3));
  // 1.4 m disc, 1 m door (connectivity is conservative by one 0.1 m resolution)
  EXPECT_FALSE(open.connected({5.0, 5.0}, {15.0, 5.0}, 0.7));
}

TEST(Geometry, InvalidMapIsRejectedWithItsReason) {
  MapDescription m;
  m.circles.push_back({"bad", {1.0, 1.0}, -1.0});
  const auto g = MapGeometry::build(m);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("circle 'bad'"), std::string::npos) << g.error().message;
}

TEST(Geometry, SampleMapsAreValid) {
  for (const MapDescription& m : {corridor_map(), doorway_map(), rooms_map(), open_hall_map(),
                                  warehouse_map(30.0, 1), closed_room_map()}) {
    const Status s = validate_map(m);
    EXPECT_TRUE(s.ok()) << m.name << ": " << (s.ok() ? "" : s.error().message);
  }
}

}  // namespace
}  // namespace digfleet::planner
