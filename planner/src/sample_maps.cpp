#include "digfleet/planner/sample_maps.hpp"

#include <string>

#include "digfleet/core/rng.hpp"

namespace digfleet::planner {
namespace {

constexpr double kWall = 0.2;  // m, wall thickness

void add_wall(MapDescription& m, Vec2 a, Vec2 b) {
  m.walls.push_back({"wall-" + std::to_string(m.walls.size()), a, b, kWall});
}

void add_box(MapDescription& m, const std::string& name, Vec2 lo, Vec2 hi) {
  m.polygons.push_back({name, {{lo.x, lo.y}, {hi.x, lo.y}, {hi.x, hi.y}, {lo.x, hi.y}}});
}

}  // namespace

MapDescription corridor_map(double width, double length) {
  MapDescription m;
  m.name = "corridor";
  const double east = 6.0 + length;
  m.min_corner = {0.0, 0.0};
  m.max_corner = {east + 6.0, 6.0};
  const double lo = 3.0 - 0.5 * width - 0.5 * kWall;  // wall centre lines, so the gap is `width`
  const double hi = 3.0 + 0.5 * width + 0.5 * kWall;
  // Solid fill between the rooms on both sides of the corridor: nothing passes around it.
  add_box(m, "fill-south", {6.0, 0.0}, {east, lo});
  add_box(m, "fill-north", {6.0, hi}, {east, 6.0});
  return m;
}

MapDescription doorway_map(double door_width) {
  MapDescription m;
  m.name = "doorway";
  m.min_corner = {0.0, 0.0};
  m.max_corner = {20.0, 10.0};
  add_wall(m, {10.0, 0.0}, {10.0, 5.0 - 0.5 * door_width});
  add_wall(m, {10.0, 5.0 + 0.5 * door_width}, {10.0, 10.0});
  return m;
}

MapDescription closed_room_map() {
  MapDescription m = doorway_map();
  m.name = "closed-room";
  add_wall(m, {10.0, 4.0}, {10.0, 6.0});
  return m;
}

MapDescription rooms_map() {
  MapDescription m;
  m.name = "rooms";
  m.min_corner = {0.0, 0.0};
  m.max_corner = {20.0, 20.0};
  // Wall x = 10 with doors at y in [4, 5.2] and [14, 15.2]; wall y = 10 with doors at x in
  // [3, 4.2] and [15, 16.2].
  add_wall(m, {10.0, 0.0}, {10.0, 4.0});
  add_wall(m, {10.0, 5.2}, {10.0, 14.0});
  add_wall(m, {10.0, 15.2}, {10.0, 20.0});
  add_wall(m, {0.0, 10.0}, {3.0, 10.0});
  add_wall(m, {4.2, 10.0}, {15.0, 10.0});
  add_wall(m, {16.2, 10.0}, {20.0, 10.0});
  add_box(m, "table-1", {4.0, 4.0}, {6.0, 5.0});
  add_box(m, "table-2", {14.0, 6.0}, {16.0, 7.5});
  add_box(m, "sofa", {3.0, 15.0}, {6.0, 16.0});
  m.circles.push_back({"plant", {15.0, 15.0}, 0.5});
  return m;
}

MapDescription open_hall_map() {
  MapDescription m;
  m.name = "open-hall";
  m.min_corner = {0.0, 0.0};
  m.max_corner = {30.0, 30.0};
  for (int i = 1; i <= 3; ++i) {
    for (int j = 1; j <= 3; ++j) {
      m.circles.push_back(
          {"pillar-" + std::to_string(i) + std::to_string(j), {7.5 * i, 7.5 * j}, 0.4});
    }
  }
  return m;
}

MapDescription warehouse_map(double size, std::uint64_t seed) {
  MapDescription m;
  m.name = "warehouse";
  m.min_corner = {0.0, 0.0};
  m.max_corner = {size, size};
  Rng rng(seed);
  // Shelf rows along x, 1 m deep, with 2 m aisles between rows; each row is broken by cross
  // aisles every ~8 m. Pallets sit in the aisles at random, never closing them.
  int shelf = 0;
  for (double y = 3.0; y + 1.0 < size - 2.5; y += 3.0) {
    double x = 2.5;
    while (x < size - 2.5) {
      const double len = std::min(rng.uniform(4.0, 7.0), size - 2.5 - x);
      if (len > 1.0) add_box(m, "shelf-" + std::to_string(shelf++), {x, y}, {x + len, y + 1.0});
      x += len + rng.uniform(1.4, 2.2);
    }
  }
  int pallet = 0;
  for (double y = 4.0; y + 1.0 < size - 2.5; y += 3.0) {
    // One pallet per aisle, 0.6 m square, against the shelf row below: the aisle keeps 1.4 m.
    const double x = rng.uniform(3.0, size - 4.0);
    add_box(m, "pallet-" + std::to_string(pallet++), {x, y}, {x + 0.6, y + 0.6});
  }
  for (int i = 0; i < 4; ++i) {
    m.circles.push_back({"pillar-" + std::to_string(i), {rng.uniform(1.0, size - 1.0), 1.2}, 0.3});
  }
  return m;
}

}  // namespace digfleet::planner
