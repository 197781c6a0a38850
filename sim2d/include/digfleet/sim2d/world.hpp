#pragma once
// The simulated world: a map's walls and obstacles as Box2D static bodies (zero gravity,
// top-down), differential-drive robots as dynamic bodies with the lateral friction impulse of
// top-down vehicle physics, and people as kinematic bodies following scripted routes.
// Fixed time step, deterministic (same inputs in the same order give the same hash), headless.
// Box2D stays behind the pimpl: no Box2D type appears in this header.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/synth/gesture.hpp"

namespace digfleet::sim2d {

struct WorldConfig {
  double time_step_s = 1.0 / 60.0;  // s, the fixed physics step
  int velocity_iterations = 8;      // Box2D solver iterations
  int position_iterations = 3;
};

// A differential-drive base: two driven wheels on an axle of `wheel_base`, a circular footprint.
struct RobotConfig {
  double radius = 0.3;                 // m, footprint (a disk)
  double mass = 40.0;                  // kg
  double wheel_base = 0.45;            // m, distance between the wheels
  double max_wheel_speed = 1.5;        // m/s, each wheel
  double max_speed = 1.2;              // m/s, forward or backward speed of the base
  double max_accel = 1.0;              // m/s^2, linear acceleration and deceleration
  double max_turn_rate = 1.8;          // rad/s
  double max_angular_accel = 4.0;      // rad/s^2
  double max_drive_force = 400.0;      // N, traction: what the wheels can push against a wall
  double max_lateral_impulse = 200.0;  // N s per step cap of the sideways friction impulse
};

// Handles carry the index and a generation (stale handles from another world are rejected).
struct RobotId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  bool operator==(const RobotId&) const = default;
};
struct PersonId {
  std::uint32_t index = 0;
  std::uint32_t generation = 0;
  bool operator==(const PersonId&) const = default;
};

struct RobotState {
  std::string name;
  Pose2D pose;                 // m, m, rad
  double speed = 0.0;          // m/s along the heading (signed)
  double lateral_speed = 0.0;  // m/s sideways (should stay ~0)
  double turn_rate = 0.0;      // rad/s
  double left_wheel = 0.0;     // m/s, the rate-limited wheel speeds actually driven
  double right_wheel = 0.0;    // m/s
  double odometer = 0.0;       // m, path length travelled
  int collisions = 0;          // contacts begun with walls, obstacles, robots or people
};

// A point of a person's route: walk there at `speed`, then wait `pause_s`.
struct Waypoint {
  Vec2 position;              // m
  double speed = 1.2;         // m/s on the way here
  double pause_s = 0.0;       // s waited on arrival
  std::optional<double> yaw;  // rad, faced while waiting (default: the walking direction)
};

// From `start_s` on, the person performs `gesture` (until the next cue).
struct GestureCue {
  double start_s = 0.0;
  synth::Gesture gesture = synth::Gesture::kNull;
};

struct PersonSpec {
  std::string name;
  Pose2D start;                      // m, m, rad (yaw: the facing while standing)
  std::vector<Waypoint> route;       // empty: stands at `start`
  bool loop = false;                 // walk the route again from the first waypoint
  std::vector<GestureCue> gestures;  // sorted by start_s; before the first: null
  double radius = 0.25;              // m, body footprint
  int performer_id = 0;              // synth performer (appearance and height)
};

struct PersonState {
  std::string name;
  Pose2D pose;    // m, m, rad (yaw: where the person faces)
  Vec2 velocity;  // m/s
  synth::Gesture gesture = synth::Gesture::kNull;
  double gesture_start_s = 0.0;  // when the current gesture began (s, world time)
  int performer_id = 0;
  double height_m = 1.72;  // of the performer
  bool route_done = false;
};

struct CollisionEvent {
  double time_s = 0.0;
  RobotId robot;
  enum class Other { kStatic, kRobot, kPerson } other_kind = Other::kStatic;
  std::string other;  // element name ("wall 'north'", "robot 'r2'", "person 'ann'")
  Vec2 point;         // m, a contact point
};

struct RayHit {
  bool hit = false;
  Vec2 point;             // m
  double distance = 0.0;  // m from the ray's start
  std::string element;    // what was hit
};

class World {
 public:
  // Builds the static bodies of a validated map; an invalid map gives validate_map's error.
  static Result<World> create(const MapDescription& map, const WorldConfig& config = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // A robot at rest at `pose`; rejected when its footprint overlaps a wall, obstacle, robot or
  // person or leaves the bounds, or the config is not positive.
  Result<RobotId> add_robot(const std::string& name, const Pose2D& pose,
                            const RobotConfig& config = {});
  Result<PersonId> add_person(const PersonSpec& spec);

  // Commands: wheel speeds (m/s), or a body twist converted to wheel speeds
  // (left = v - w b / 2, right = v + w b / 2). Both are then limited by the robot's config.
  Status set_wheel_speeds(RobotId robot, double left, double right);
  Status set_velocity(RobotId robot, double speed, double turn_rate);
  // Changes a person's current gesture now (overrides the script until its next cue).
  Status set_gesture(PersonId person, synth::Gesture gesture);

  void step();                       // one fixed step
  void step_for(double duration_s);  // whole steps covering duration_s
  double time_s() const;
  std::int64_t step_count() const;
  const WorldConfig& config() const;
  const MapDescription& map() const;

  std::vector<RobotId> robots() const;
  std::vector<PersonId> people() const;
  std::optional<RobotId> find_robot(const std::string& name) const;
  std::optional<PersonId> find_person(const std::string& name) const;
  Result<RobotState> robot(RobotId id) const;
  Result<PersonState> person(PersonId id) const;
  Result<RobotConfig> robot_config(RobotId id) const;

  // Every contact begun since the world was created, in order.
  const std::vector<CollisionEvent>& collisions() const;

  // First wall or obstacle (static bodies only) on the segment from -> to.
  RayHit ray_cast_static(const Vec2& from, const Vec2& to) const;
  // Distance from a point to the nearest wall or obstacle surface (m), capped at max_range.
  double obstacle_distance(const Vec2& point, double max_range) const;

  // FNV-1a hash of the time and every robot's and person's pose and velocity (the float bits):
  // the golden determinism check.
  std::uint64_t hash() const;

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::sim2d
