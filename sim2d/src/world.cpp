#include "digfleet/sim2d/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>

#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/map_io.hpp"
#include "digfleet/synth/performer.hpp"
#include "map_geometry.hpp"

namespace digfleet::sim2d {
namespace {

// Body user data: the kind in the high 32 bits, the index in the low ones.
enum class Kind : std::uintptr_t { kStatic = 1, kRobot = 2, kPerson = 3 };

std::uintptr_t tag(Kind kind, std::size_t index) {
  return (static_cast<std::uintptr_t>(kind) << 32) | static_cast<std::uintptr_t>(index);
}
Kind kind_of(std::uintptr_t t) {
  return static_cast<Kind>(t >> 32);
}
std::size_t index_of(std::uintptr_t t) {
  return static_cast<std::size_t>(t & 0xFFFFFFFFu);
}

b2Vec2 to_b2(const Vec2& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y)};
}

std::uint32_t next_generation() {
  static std::atomic<std::uint32_t> counter{1};
  return counter.fetch_add(1);
}

struct RobotData {
  std::string name;
  RobotConfig config;
  b2Body* body = nullptr;
  double command_left = 0.0, command_right = 0.0;  // m/s, as commanded
  double drive_speed = 0.0, drive_turn = 0.0;      // m/s, rad/s after the limits
  double odometer = 0.0;
  int collisions = 0;
};

struct PersonData {
  PersonSpec spec;
  b2Body* body = nullptr;
  std::size_t next_waypoint = 0;
  double wait_until = -1.0;  // s; >= 0 while pausing at a waypoint
  double yaw = 0.0;
  bool done = false;
  std::optional<GestureCue> override_cue;
  double height_m = 1.72;
};

}  // namespace

struct World::Impl : public b2ContactListener {
  std::unique_ptr<b2World> world;
  MapDescription map;
  WorldConfig config;
  std::uint32_t generation = next_generation();
  double time = 0.0;
  std::int64_t steps = 0;
  std::vector<std::string> static_names;
  std::vector<RobotData> robots;
  std::vector<PersonData> people;
  std::vector<CollisionEvent> collisions;

  std::string name_of(std::uintptr_t t) const {
    const std::size_t i = index_of(t);
    switch (kind_of(t)) {
      case Kind::kStatic:
        return static_names[i];
      case Kind::kRobot:
        return "robot '" + robots[i].name + "'";
      case Kind::kPerson:
        return "person '" + people[i].spec.name + "'";
    }
    return "unknown";
  }

  void BeginContact(b2Contact* contact) override {
    const std::uintptr_t a = contact->GetFixtureA()->GetBody()->GetUserData().pointer;
    const std::uintptr_t b = contact->GetFixtureB()->GetBody()->GetUserData().pointer;
    b2WorldManifold manifold;
    contact->GetWorldManifold(&manifold);
    const Vec2 point{manifold.points[0].x, manifold.points[0].y};
    const auto record = [&](std::uintptr_t self, std::uintptr_t other) {
      if (kind_of(self) != Kind::kRobot) return;
      RobotData& robot = robots[index_of(self)];
      ++robot.collisions;
      CollisionEvent event;
      event.time_s = time;
      event.robot = {static_cast<std::uint32_t>(index_of(self)), generation};
      event.other_kind = kind_of(other) == Kind::kStatic  ? CollisionEvent::Other::kStatic
                         : kind_of(other) == Kind::kRobot ? CollisionEvent::Other::kRobot
                                                          : CollisionEvent::Other::kPerson;
      event.other = name_of(other);
      event.point = point;
      collisions.push_back(std::move(event));
    };
    record(a, b);
    record(b, a);
  }

  b2Body* add_static(const std::string& name) {
    b2BodyDef def;
    def.type = b2_staticBody;
    def.userData.pointer = tag(Kind::kStatic, static_names.size());
    static_names.push_back(name);
    return world->CreateBody(&def);
  }

  void build_statics() {
    using map_detail::element_name;
    {
      // The bounds: a clockwise loop, so that its one-sided edges face the inside.
      b2Body* body = add_static("the map bounds");
      const b2Vec2 corners[4] = {to_b2(map.min_corner), to_b2({map.min_corner.x, map.max_corner.y}),
                                 to_b2(map.max_corner),
                                 to_b2({map.max_corner.x, map.min_corner.y})};
      b2ChainShape chain;
      chain.CreateLoop(corners, 4);
      body->CreateFixture(&chain, 0.0f);
    }
    for (std::size_t i = 0; i < map.walls.size(); ++i) {
      const Wall& w = map.walls[i];
      b2Body* body = add_static(element_name("wall", i, w.name));
      b2PolygonShape box;
      const Vec2 centre{0.5 * (w.from.x + w.to.x), 0.5 * (w.from.y + w.to.y)};
      const double angle = std::atan2(w.to.y - w.from.y, w.to.x - w.from.x);
      box.SetAsBox(static_cast<float>(wall_half_length(w)), static_cast<float>(0.5 * w.thickness),
                   to_b2(centre), static_cast<float>(angle));
      body->CreateFixture(&box, 0.0f);
    }
    for (std::size_t i = 0; i < map.polygons.size(); ++i) {
      // Simple polygons may be concave: a counter-clockwise chain loop (solid from outside).
      std::vector<b2Vec2> vertices;
      for (const Vec2& v : map.polygons[i].vertices) vertices.push_back(to_b2(v));
      if (map_detail::twice_signed_area(map.polygons[i].vertices) < 0.0) {
        std::reverse(vertices.begin(), vertices.end());
      }
      b2Body* body = add_static(element_name("polygon", i, map.polygons[i].name));
      b2ChainShape chain;
      chain.CreateLoop(vertices.data(), static_cast<int32>(vertices.size()));
      body->CreateFixture(&chain, 0.0f);
    }
    for (std::size_t i = 0; i < map.circles.size(); ++i) {
      const CircleObstacle& c = map.circles[i];
      b2Body* body = add_static(element_name("circle", i, c.name));
      b2CircleShape circle;
      circle.m_p = to_b2(c.center);
      circle.m_radius = static_cast<float>(c.radius);
      body->CreateFixture(&circle, 0.0f);
    }
  }

  // Rate limits the commanded twist and applies the drive, lateral friction and turn impulses
  // of a top-down vehicle: the body reaches the driven twist in one step unless the traction
  // (max_drive_force) cannot push it there, and never slides sideways beyond the tyre grip.
  void drive(RobotData& r, double dt) {
    const RobotConfig& c = r.config;
    const double left = std::clamp(r.command_left, -c.max_wheel_speed, c.max_wheel_speed);
    const double right = std::clamp(r.command_right, -c.max_wheel_speed, c.max_wheel_speed);
    const double speed = std::clamp(0.5 * (left + right), -c.max_speed, c.max_speed);
    const double turn =
        std::clamp((right - left) / c.wheel_base, -c.max_turn_rate, c.max_turn_rate);
    r.drive_speed = pursuit::rate_limit(r.drive_speed, speed, c.max_accel * dt);
    r.drive_turn = pursuit::rate_limit(r.drive_turn, turn, c.max_angular_accel * dt);

    b2Body* body = r.body;
    const float mass = body->GetMass();
    const b2Vec2 forward = body->GetWorldVector({1.0f, 0.0f});
    const b2Vec2 lateral = body->GetWorldVector({0.0f, 1.0f});
    const b2Vec2 velocity = body->GetLinearVelocity();
    const auto cap = [](float value, double limit) {
      return std::clamp(value, static_cast<float>(-limit), static_cast<float>(limit));
    };
    const float lateral_impulse = cap(-mass * b2Dot(velocity, lateral), c.max_lateral_impulse);
    const float drive_impulse =
        cap(mass * (static_cast<float>(r.drive_speed) - b2Dot(velocity, forward)),
            c.max_drive_force * dt);
    body->ApplyLinearImpulseToCenter(lateral_impulse * lateral + drive_impulse * forward, true);
    const float turn_impulse =
        cap(body->GetInertia() * (static_cast<float>(r.drive_turn) - body->GetAngularVelocity()),
            c.max_drive_force * 0.5 * c.wheel_base * dt);
    body->ApplyAngularImpulse(turn_impulse, true);
  }

  void walk(PersonData& p, double dt) {
    const auto& route = p.spec.route;
    b2Vec2 velocity{0.0f, 0.0f};
    if (!p.done && !route.empty()) {
      if (p.wait_until >= 0.0) {
        if (time + 1e-9 >= p.wait_until) p.wait_until = -1.0;
      }
      if (p.wait_until < 0.0) {
        const Waypoint& target = route[p.next_waypoint];
        const b2Vec2 position = p.body->GetPosition();
        const double dx = target.position.x - position.x, dy = target.position.y - position.y;
        const double distance = std::hypot(dx, dy);
        if (distance < 1e-4) {
          // Arrived: pause, face the waypoint's yaw, go on to the next one.
          if (target.yaw) p.yaw = *target.yaw;
          p.wait_until = time + target.pause_s;
          if (++p.next_waypoint == route.size()) {
            p.next_waypoint = 0;
            p.done = !p.spec.loop;
          }
        } else {
          const double speed = std::min(target.speed, distance / dt);
          velocity = {static_cast<float>(speed * dx / distance),
                      static_cast<float>(speed * dy / distance)};
          p.yaw = std::atan2(dy, dx);
        }
      }
    }
    p.body->SetLinearVelocity(velocity);
  }
};

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

Result<World> World::create(const MapDescription& map, const WorldConfig& config) {
  if (const Status s = validate_map(map); !s) return s.error();
  if (!(config.time_step_s > 0.0) || config.velocity_iterations < 1 ||
      config.position_iterations < 1) {
    return Error{"world config: time_step_s and the solver iterations must be positive"};
  }
  auto impl = std::make_unique<Impl>();
  impl->map = map;
  impl->config = config;
  impl->world = std::make_unique<b2World>(b2Vec2{0.0f, 0.0f});
  impl->world->SetAllowSleeping(false);
  impl->world->SetContactListener(impl.get());
  impl->build_statics();
  return World(std::move(impl));
}

Result<RobotId> World::add_robot(const std::string& name, const Pose2D& pose,
                                 const RobotConfig& c) {
  const std::string what = "robot '" + name + "'";
  if (find_robot(name)) return Error{what + ": a robot of that name exists"};
  if (!(c.radius > 0 && c.mass > 0 && c.wheel_base > 0 && c.max_wheel_speed > 0 &&
        c.max_speed > 0 && c.max_accel > 0 && c.max_turn_rate > 0 && c.max_angular_accel > 0 &&
        c.max_drive_force > 0 && c.max_lateral_impulse > 0)) {
    return Error{what + ": every robot config value must be positive"};
  }
  if (const Status s = check_placement(impl_->map, {pose.x, pose.y}, c.radius, what); !s) {
    return s.error();
  }
  for (const RobotData& other : impl_->robots) {
    const b2Vec2 p = other.body->GetPosition();
    if (std::hypot(p.x - pose.x, p.y - pose.y) < c.radius + other.config.radius) {
      return Error{what + " overlaps robot '" + other.name + "'"};
    }
  }
  for (const PersonData& other : impl_->people) {
    const b2Vec2 p = other.body->GetPosition();
    if (std::hypot(p.x - pose.x, p.y - pose.y) < c.radius + other.spec.radius) {
      return Error{what + " overlaps person '" + other.spec.name + "'"};
    }
  }
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position = to_b2({pose.x, pose.y});
  def.angle = static_cast<float>(pose.yaw);
  def.userData.pointer = tag(Kind::kRobot, impl_->robots.size());
  b2Body* body = impl_->world->CreateBody(&def);
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(c.radius);
  b2FixtureDef fixture;
  fixture.shape = &circle;
  fixture.density = static_cast<float>(c.mass / (M_PI * c.radius * c.radius));
  fixture.friction = 0.3f;
  fixture.restitution = 0.0f;
  body->CreateFixture(&fixture);
  RobotData data;
  data.name = name;
  data.config = c;
  data.body = body;
  impl_->robots.push_back(std::move(data));
  return RobotId{static_cast<std::uint32_t>(impl_->robots.size() - 1), impl_->generation};
}

Result<PersonId> World::add_person(const PersonSpec& spec) {
  const std::string what = "person '" + spec.name + "'";
  if (find_person(spec.name)) return Error{what + ": a person of that name exists"};
  if (!(spec.radius > 0)) return Error{what + ": radius must be positive"};
  if (const Status s = check_placement(impl_->map, {spec.start.x, spec.start.y}, spec.radius, what);
      !s) {
    return s.error();
  }
  for (std::size_t i = 0; i < spec.route.size(); ++i) {
    const Waypoint& w = spec.route[i];
    if (!(w.speed > 0) || w.pause_s < 0) {
      return Error{what + ": waypoint " + std::to_string(i) +
                   ": speed must be positive and pause_s not negative"};
    }
    if (clearance(impl_->map, w.position) < 0) {
      return Error{what + ": waypoint " + std::to_string(i) + " is inside an obstacle"};
    }
  }
  for (std::size_t i = 1; i < spec.gestures.size(); ++i) {
    if (spec.gestures[i].start_s < spec.gestures[i - 1].start_s) {
      return Error{what + ": gesture cues must be sorted by start_s"};
    }
  }
  b2BodyDef def;
  def.type = b2_kinematicBody;
  def.position = to_b2({spec.start.x, spec.start.y});
  def.userData.pointer = tag(Kind::kPerson, impl_->people.size());
  b2Body* body = impl_->world->CreateBody(&def);
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(spec.radius);
  body->CreateFixture(&circle, 1.0f);
  PersonData data;
  data.spec = spec;
  data.body = body;
  data.yaw = spec.start.yaw;
  data.height_m = synth::performer_traits(spec.performer_id).height_m;
  impl_->people.push_back(std::move(data));
  return PersonId{static_cast<std::uint32_t>(impl_->people.size() - 1), impl_->generation};
}

namespace {
template <typename Id, typename Vector>
auto* lookup(Vector& items, Id id, std::uint32_t generation) {
  return id.generation == generation && id.index < items.size() ? &items[id.index] : nullptr;
}
}  // namespace

Status World::set_wheel_speeds(RobotId id, double left, double right) {
  RobotData* r = lookup(impl_->robots, id, impl_->generation);
  if (r == nullptr) return Error{"set_wheel_speeds: no such robot in this world"};
  if (!std::isfinite(left) || !std::isfinite(right)) {
    return Error{"set_wheel_speeds: robot '" + r->name + "': wheel speeds must be finite"};
  }
  r->command_left = left;
  r->command_right = right;
  return Status::success();
}

Status World::set_velocity(RobotId id, double speed, double turn_rate) {
  const RobotData* r = lookup(impl_->robots, id, impl_->generation);
  if (r == nullptr) return Error{"set_velocity: no such robot in this world"};
  const double half = 0.5 * r->config.wheel_base * turn_rate;
  return set_wheel_speeds(id, speed - half, speed + half);
}

Status World::set_gesture(PersonId id, synth::Gesture gesture) {
  PersonData* p = lookup(impl_->people, id, impl_->generation);
  if (p == nullptr) return Error{"set_gesture: no such person in this world"};
  p->override_cue = GestureCue{impl_->time, gesture};
  return Status::success();
}

void World::step() {
  Impl& w = *impl_;
  const double dt = w.config.time_step_s;
  for (RobotData& r : w.robots) w.drive(r, dt);
  for (PersonData& p : w.people) w.walk(p, dt);
  std::vector<b2Vec2> before;
  before.reserve(w.robots.size());
  for (const RobotData& r : w.robots) before.push_back(r.body->GetPosition());
  w.world->Step(static_cast<float>(dt), w.config.velocity_iterations, w.config.position_iterations);
  for (std::size_t i = 0; i < w.robots.size(); ++i) {
    w.robots[i].odometer += (w.robots[i].body->GetPosition() - before[i]).Length();
  }
  ++w.steps;
  w.time = static_cast<double>(w.steps) * dt;
}

void World::step_for(double duration_s) {
  const auto n = static_cast<std::int64_t>(std::llround(duration_s / impl_->config.time_step_s));
  for (std::int64_t i = 0; i < n; ++i) step();
}

double World::time_s() const {
  return impl_->time;
}
std::int64_t World::step_count() const {
  return impl_->steps;
}
const WorldConfig& World::config() const {
  return impl_->config;
}
const MapDescription& World::map() const {
  return impl_->map;
}

std::vector<RobotId> World::robots() const {
  std::vector<RobotId> ids;
  for (std::size_t i = 0; i < impl_->robots.size(); ++i) {
    ids.push_back({static_cast<std::uint32_t>(i), impl_->generation});
  }
  return ids;
}

std::vector<PersonId> World::people() const {
  std::vector<PersonId> ids;
  for (std::size_t i = 0; i < impl_->people.size(); ++i) {
    ids.push_back({static_cast<std::uint32_t>(i), impl_->generation});
  }
  return ids;
}

std::optional<RobotId> World::find_robot(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->robots.size(); ++i) {
    if (impl_->robots[i].name == name)
      return RobotId{static_cast<std::uint32_t>(i), impl_->generation};
  }
  return std::nullopt;
}

std::optional<PersonId> World::find_person(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->people.size(); ++i) {
    if (impl_->people[i].spec.name == name) {
      return PersonId{static_cast<std::uint32_t>(i), impl_->generation};
    }
  }
  return std::nullopt;
}

Result<RobotState> World::robot(RobotId id) const {
  const RobotData* r = lookup(impl_->robots, id, impl_->generation);
  if (r == nullptr) return Error{"robot: no such robot in this world"};
  const b2Body* body = r->body;
  const b2Vec2 p = body->GetPosition();
  const b2Vec2 v = body->GetLinearVelocity();
  const b2Vec2 forward = body->GetWorldVector({1.0f, 0.0f});
  const b2Vec2 lateral = body->GetWorldVector({0.0f, 1.0f});
  RobotState s;
  s.name = r->name;
  s.pose = {p.x, p.y, std::remainder(static_cast<double>(body->GetAngle()), 2.0 * M_PI)};
  s.speed = b2Dot(v, forward);
  s.lateral_speed = b2Dot(v, lateral);
  s.turn_rate = body->GetAngularVelocity();
  s.left_wheel = r->drive_speed - 0.5 * r->config.wheel_base * r->drive_turn;
  s.right_wheel = r->drive_speed + 0.5 * r->config.wheel_base * r->drive_turn;
  s.odometer = r->odometer;
  s.collisions = r->collisions;
  return s;
}

Result<RobotConfig> World::robot_config(RobotId id) const {
  const RobotData* r = lookup(impl_->robots, id, impl_->generation);
  if (r == nullptr) return Error{"robot_config: no such robot in this world"};
  return r->config;
}

Result<PersonState> World::person(PersonId id) const {
  const PersonData* p = lookup(impl_->people, id, impl_->generation);
  if (p == nullptr) return Error{"person: no such person in this world"};
  const b2Vec2 position = p->body->GetPosition();
  const b2Vec2 v = p->body->GetLinearVelocity();
  PersonState s;
  s.name = p->spec.name;
  s.pose = {position.x, position.y, p->yaw};
  s.velocity = {v.x, v.y};
  s.performer_id = p->spec.performer_id;
  s.height_m = p->height_m;
  s.route_done = p->spec.route.empty() || p->done;
  // The current gesture: the latest cue (scripted or set) that has started.
  std::optional<GestureCue> current;
  for (const GestureCue& cue : p->spec.gestures) {
    if (cue.start_s <= impl_->time + 1e-9) current = cue;
  }
  if (p->override_cue && (!current || p->override_cue->start_s >= current->start_s)) {
    current = p->override_cue;
  }
  if (current) {
    s.gesture = current->gesture;
    s.gesture_start_s = current->start_s;
  }
  return s;
}

const std::vector<CollisionEvent>& World::collisions() const {
  return impl_->collisions;
}

namespace {
class StaticRayCallback : public b2RayCastCallback {
 public:
  float ReportFixture(b2Fixture* fixture, const b2Vec2& point, const b2Vec2&,
                      float fraction) override {
    if (fixture->GetBody()->GetType() != b2_staticBody) return -1.0f;  // see through bodies
    if (fraction < best_fraction) {
      best_fraction = fraction;
      best_point = point;
      best_tag = fixture->GetBody()->GetUserData().pointer;
    }
    return fraction;  // clip the ray: only nearer hits are reported from now on
  }
  float best_fraction = 2.0f;
  b2Vec2 best_point{0.0f, 0.0f};
  std::uintptr_t best_tag = 0;
};
}  // namespace

RayHit World::ray_cast_static(const Vec2& from, const Vec2& to) const {
  RayHit hit;
  const double length = std::hypot(to.x - from.x, to.y - from.y);
  if (length < 1e-6) return hit;
  StaticRayCallback callback;
  impl_->world->RayCast(&callback, to_b2(from), to_b2(to));
  if (callback.best_fraction <= 1.0f) {
    hit.hit = true;
    hit.point = {callback.best_point.x, callback.best_point.y};
    hit.distance = callback.best_fraction * length;
    hit.element = impl_->name_of(callback.best_tag);
  }
  return hit;
}

double World::obstacle_distance(const Vec2& point, double max_range) const {
  return std::min(max_range, signed_clearance(impl_->map, point));
}

std::uint64_t World::hash() const {
  std::uint64_t h = 0xCBF29CE484222325ull;
  const auto mix = [&h](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      h ^= bytes[i];
      h *= 0x100000001B3ull;
    }
  };
  const auto mix_body = [&](const b2Body* body) {
    const b2Vec2 p = body->GetPosition();
    const b2Vec2 v = body->GetLinearVelocity();
    const float values[6] = {p.x, p.y, body->GetAngle(), v.x, v.y, body->GetAngularVelocity()};
    mix(values, sizeof(values));
  };
  mix(&impl_->steps, sizeof(impl_->steps));
  for (const RobotData& r : impl_->robots) {
    mix_body(r.body);
    mix(&r.collisions, sizeof(r.collisions));
  }
  for (const PersonData& p : impl_->people) {
    mix_body(p.body);
    mix(&p.yaw, sizeof(p.yaw));
  }
  return h;
}

}  // namespace digfleet::sim2d
