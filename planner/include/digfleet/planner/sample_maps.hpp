#pragma once
// Reference maps for tests, benchmarks and scenarios: each a valid MapDescription in metres.

#include <cstdint>

#include "digfleet/core/map.hpp"

namespace digfleet::planner {

// Two 6 x 6 m rooms joined by a straight corridor `width` wide and `length` long along x; the
// corridor runs along y = 3. West room [0, 6] x [0, 6]; east room starts at 6 + length.
MapDescription corridor_map(double width = 1.0, double length = 8.0);

// Two 10 x 10 m rooms side by side, split at x = 10 by a wall with one door `door_width` wide
// centred at y = 5.
MapDescription doorway_map(double door_width = 1.0);

// A 20 x 20 m floor of four rooms (walls at x = 10 and y = 10) with one door in each wall
// segment, plus a few furniture boxes.
MapDescription rooms_map();

// A 30 x 30 m open hall with a few round pillars.
MapDescription open_hall_map();

// A cluttered warehouse of `size` x `size` m (>= 30): rows of shelves with aisles, cross
// aisles, pallets (boxes) and pillars placed deterministically from `seed`.
MapDescription warehouse_map(double size = 30.0, std::uint64_t seed = 1);

// doorway_map with the door closed off: the east room [10, 20] x [0, 10] cannot be reached.
MapDescription closed_room_map();

}  // namespace digfleet::planner
