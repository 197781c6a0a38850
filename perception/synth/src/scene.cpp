#include "digfleet/synth/scene.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "digfleet/core/rng.hpp"

namespace digfleet::synth {
namespace {

constexpr std::array<std::string_view, kEnvironmentCount> kEnvironmentNames = {
    "indoor-room", "corridor", "street", "park", "parking-lot"};
constexpr std::array<std::string_view, kLightingCount> kLightingNames = {
    "indoor-controlled", "bright-sunlight", "overcast", "sudden-change"};
constexpr std::array<std::string_view, kLevelCount> kLevelNames = {"none", "mild", "moderate",
                                                                   "severe"};

template <typename Enum, std::size_t N>
std::optional<Enum> parse_name(const std::array<std::string_view, N>& names,
                               std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<Enum>(i);
  }
  return std::nullopt;
}

Rgb grey(double v) {
  return {static_cast<float>(v), static_cast<float>(v), static_cast<float>(v)};
}
Rgb tint(Rng& rng, Rgb base, double spread) {
  auto jitter = [&](float c) {
    return static_cast<float>(std::clamp(c * (1 + rng.uniform(-spread, spread)), 0.0, 1.0));
  };
  return {jitter(base.r), jitter(base.g), jitter(base.b)};
}

SceneObject box(Vec3 min, Vec3 max, SurfaceStyle style) {
  SceneObject o;
  o.shape = SceneObject::Shape::kBox;
  o.min = min;
  o.max = max;
  o.style = style;
  return o;
}
SceneObject sphere(Vec3 centre, double radius, SurfaceStyle style) {
  SceneObject o;
  o.shape = SceneObject::Shape::kSphere;
  o.centre = centre;
  o.radius_m = radius;
  o.style = style;
  return o;
}
SceneObject cylinder(Vec3 base, double radius, double height, SurfaceStyle style) {
  SceneObject o;
  o.shape = SceneObject::Shape::kCylinder;
  o.centre = base;
  o.radius_m = radius;
  o.min = base;
  o.max = base + Vec3{0, height, 0};
  o.style = style;
  return o;
}

// True when a footprint [x0, x1] x [z0, z1] would intrude on the performer's line of sight.
bool blocks_view(const SceneRequest& r, double x0, double x1, double z0, double z1) {
  if (z0 > r.keep_clear_until_m) return false;
  // The clear corridor widens linearly from the camera to the performer.
  const double half = r.keep_clear_half_width_m;
  const double line0 = r.clear_line_x * std::clamp(z0 / r.keep_clear_until_m, 0.0, 1.0);
  const double line1 = r.clear_line_x * std::clamp(z1 / r.keep_clear_until_m, 0.0, 1.0);
  const double lo = std::min(line0, line1) - half, hi = std::max(line0, line1) + half;
  return x1 > lo && x0 < hi;
}

void add_tree(Scene& scene, Rng& rng, double x, double z) {
  const double trunk_h = rng.uniform(1.6, 3.0);
  SurfaceStyle bark{
      Material::kBark, tint(rng, {0.22f, 0.16f, 0.1f}, 0.2), {0.1f, 0.07f, 0.05f}, 0.2};
  scene.objects.push_back(cylinder({x, 0, z}, rng.uniform(0.12, 0.25), trunk_h, bark));
  SurfaceStyle leaves{
      Material::kFoliage, tint(rng, {0.12f, 0.28f, 0.08f}, 0.35), {0.05f, 0.14f, 0.04f}, 0.3};
  const double r = rng.uniform(1.0, 2.0);
  scene.objects.push_back(sphere({x, trunk_h + r * 0.7, z}, r, leaves));
}

void add_car(Scene& scene, Rng& rng, double x, double z, bool along_z) {
  const double length = rng.uniform(3.8, 4.8), width = rng.uniform(1.7, 1.9);
  const double lx = along_z ? width : length, lz = along_z ? length : width;
  SurfaceStyle body{
      Material::kCarBody, tint(rng, grey(rng.uniform(0.05, 0.8)), 0.6), {0.05f, 0.05f, 0.06f}, 1.0};
  if (rng.bernoulli(0.5)) body.base = tint(rng, {0.6f, 0.1f, 0.08f}, 0.5);
  scene.objects.push_back(
      box({x - lx / 2, 0.15, z - lz / 2}, {x + lx / 2, 0.95, z + lz / 2}, body));
  SurfaceStyle glass{Material::kGlass, {0.08f, 0.1f, 0.13f}, {0.3f, 0.35f, 0.4f}, 1.0};
  scene.objects.push_back(
      box({x - lx * 0.4, 0.95, z - lz * 0.35}, {x + lx * 0.4, 1.45, z + lz * 0.3}, glass));
}

}  // namespace

std::string_view environment_name(Environment e) {
  return kEnvironmentNames.at(static_cast<int>(e));
}
std::optional<Environment> parse_environment(std::string_view name) {
  return parse_name<Environment>(kEnvironmentNames, name);
}
bool is_indoor(Environment e) {
  return e == Environment::kIndoorRoom || e == Environment::kCorridor;
}
std::string_view lighting_name(Lighting l) {
  return kLightingNames.at(static_cast<int>(l));
}
std::optional<Lighting> parse_lighting(std::string_view name) {
  return parse_name<Lighting>(kLightingNames, name);
}
std::string_view level_name(Level l) {
  return kLevelNames.at(static_cast<int>(l));
}
std::optional<Level> parse_level(std::string_view name) {
  return parse_name<Level>(kLevelNames, name);
}

DegradationParameters degradation_parameters(Level level) {
  DegradationParameters p;
  switch (level) {
    case Level::kNone:
      break;
    case Level::kMild:  // haze: visibility ~ 300 m
      p = {3.912 / 300.0, 0.6, 6.0, 2.0, 2, 0.5};
      break;
    case Level::kModerate:  // fog: visibility ~ 100 m
      p = {3.912 / 100.0, 1.1, 4.0, 1.6, 3, 0.7};
      break;
    case Level::kSevere:  // thick fog: visibility ~ 50 m
      p = {3.912 / 50.0, 1.8, 2.5, 1.2, 4, 0.9};
      break;
  }
  return p;
}

SensorParameters sensor_parameters(Level level) {
  switch (level) {
    case Level::kNone:
      return {0.002, 0.0002, 0};
    case Level::kMild:
      return {0.006, 0.001, 60};
    case Level::kModerate:
      return {0.012, 0.003, 35};
    case Level::kSevere:
      return {0.025, 0.008, 18};
  }
  return {};
}

LightRig make_light_rig(Environment environment, Lighting lighting, std::uint64_t seed) {
  Rng rng(derive_seed(seed, 0x11647ull));
  LightRig light;
  const bool indoor = is_indoor(environment);
  Lighting base = lighting;
  if (lighting == Lighting::kSuddenChange) {
    base = indoor ? Lighting::kIndoorControlled
                  : (rng.bernoulli(0.5) ? Lighting::kBrightSunlight : Lighting::kOvercast);
  }
  if (indoor && base != Lighting::kIndoorControlled) base = Lighting::kIndoorControlled;
  switch (base) {
    case Lighting::kIndoorControlled: {
      light.key_direction = Vec3{rng.uniform(-0.3, 0.3), 1.0, rng.uniform(-0.5, 0.1)}.normalized();
      light.key_intensity = rng.uniform(0.45, 0.65);
      light.ambient = rng.uniform(0.45, 0.6);
      const double warmth = rng.uniform(0, 1);
      light.key_colour = {1.0f, static_cast<float>(0.95 - 0.08 * warmth),
                          static_cast<float>(0.9 - 0.2 * warmth)};
      light.ambient_colour = {0.95f, 0.95f, 0.95f};
      light.airlight = {0.7f, 0.7f, 0.7f};
      break;
    }
    case Lighting::kBrightSunlight: {
      const double elevation = rng.uniform(0.45, 1.1),
                   azimuth = rng.uniform(0, 2 * std::numbers::pi);
      light.key_direction = {std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                             std::cos(elevation) * std::cos(azimuth)};
      light.key_intensity = rng.uniform(1.1, 1.4);
      light.ambient = rng.uniform(0.22, 0.35);
      light.key_colour = {1.0f, 0.96f, 0.88f};
      light.ambient_colour = {0.75f, 0.85f, 1.0f};
      light.exposure = rng.uniform(1.0, 1.25);
      light.hard_shadows = true;
      light.sky_zenith = {0.18f, 0.38f, 0.85f};
      light.sky_horizon = {0.6f, 0.75f, 0.95f};
      light.airlight = {0.78f, 0.84f, 0.92f};
      break;
    }
    case Lighting::kOvercast:
    case Lighting::kSuddenChange: {
      light.key_direction = Vec3{rng.uniform(-0.3, 0.3), 1.0, rng.uniform(-0.3, 0.3)}.normalized();
      light.key_intensity = rng.uniform(0.12, 0.25);
      light.ambient = rng.uniform(0.75, 0.95);
      light.key_colour = {0.95f, 0.95f, 1.0f};
      light.ambient_colour = {0.88f, 0.9f, 0.95f};
      light.contrast = rng.uniform(0.65, 0.8);
      light.sky_zenith = grey(rng.uniform(0.55, 0.7));
      light.sky_horizon = grey(rng.uniform(0.7, 0.85));
      light.airlight = light.sky_horizon;
      break;
    }
  }
  return light;
}

Scene make_scene(const SceneRequest& request) {
  Rng rng(derive_seed(request.seed, 0x5CE7Eull));
  Scene scene;
  scene.environment = request.environment;
  scene.seed = request.seed;
  scene.light = make_light_rig(request.environment, request.lighting, request.seed);
  const double far = request.keep_clear_until_m;
  switch (request.environment) {
    case Environment::kIndoorRoom:
    case Environment::kCorridor: {
      const bool corridor = request.environment == Environment::kCorridor;
      scene.has_walls = true;
      scene.half_width_m = corridor ? rng.uniform(1.4, 2.2) : rng.uniform(4.0, 9.0);
      scene.half_width_m = std::max(scene.half_width_m, std::abs(request.clear_line_x) + 1.2);
      scene.depth_m = far + rng.uniform(3.0, 12.0);
      scene.ceiling_height_m = rng.uniform(2.6, corridor ? 3.2 : 4.5);
      const double floor_kind = rng.uniform();
      scene.ground =
          floor_kind < 0.5
              ? SurfaceStyle{Material::kFloorTiles, tint(rng, grey(rng.uniform(0.3, 0.7)), 0.15),
                             grey(rng.uniform(0.15, 0.4)), rng.uniform(0.3, 0.8)}
          : floor_kind < 0.75 ? SurfaceStyle{Material::kCarpet,
                                             tint(rng, {0.3f, 0.25f, 0.22f}, 0.5), grey(0.1), 0.05}
                              : SurfaceStyle{Material::kWood,
                                             tint(rng, {0.45f, 0.3f, 0.18f}, 0.3),
                                             {0.3f, 0.2f, 0.12f},
                                             rng.uniform(0.12, 0.25)};
      scene.walls = {Material::kWallPaint, tint(rng, grey(rng.uniform(0.5, 0.85)), 0.2),
                     tint(rng, grey(0.35), 0.4), rng.uniform(3.0, 8.0)};
      scene.ceiling = {Material::kWallPaint, grey(0.85), grey(0.95), 1.2};
      // Furniture and doors along the walls, never in the line of sight.
      const int items = corridor ? rng.uniform_int(3, 8) : rng.uniform_int(5, 14);
      for (int i = 0; i < items; ++i) {
        const double z = rng.uniform(2.0, scene.depth_m - 1.0);
        const double w = rng.uniform(0.4, 1.8), d = rng.uniform(0.4, 1.2),
                     h = rng.uniform(0.5, 2.0);
        const bool left = rng.bernoulli(0.5);
        const double x0 = left ? scene.half_width_m - d : -scene.half_width_m;
        if (blocks_view(request, x0, x0 + d, z, z + w)) continue;
        SurfaceStyle style =
            rng.bernoulli(0.5)
                ? SurfaceStyle{Material::kWood,
                               tint(rng, {0.4f, 0.27f, 0.15f}, 0.4),
                               {0.25f, 0.16f, 0.1f},
                               0.15}
                : SurfaceStyle{Material::kConcrete, tint(rng, grey(rng.uniform(0.2, 0.8)), 0.5),
                               grey(0.3), 0.5};
        scene.objects.push_back(box({x0, 0, z}, {x0 + d, h, z + w}, style));
      }
      break;
    }
    case Environment::kStreet: {
      scene.ground = {Material::kAsphalt, tint(rng, grey(rng.uniform(0.12, 0.22)), 0.1), grey(0.8),
                      6.0};
      const double street_half =
          std::max(rng.uniform(4.0, 8.0), std::abs(request.clear_line_x) + 2.0);
      SurfaceStyle walk{Material::kSidewalk, tint(rng, grey(rng.uniform(0.4, 0.6)), 0.1), grey(0.3),
                        rng.uniform(0.6, 1.2)};
      for (double side : {-1.0, 1.0}) {
        scene.objects.push_back(box({side > 0 ? street_half : -street_half - 3.0, 0, -5},
                                    {side > 0 ? street_half + 3.0 : -street_half, 0.15, 150},
                                    walk));
        double z = rng.uniform(-2, 6);
        while (z < 150) {
          const double length = rng.uniform(8, 25), height = rng.uniform(6, 30);
          const double x_face = side * (street_half + 3.0);
          SurfaceStyle facade{Material::kFacade, tint(rng, {0.55f, 0.45f, 0.38f}, 0.5),
                              tint(rng, {0.15f, 0.18f, 0.22f}, 0.4), rng.uniform(2.5, 3.8)};
          scene.objects.push_back(box({side > 0 ? x_face : x_face - 15, 0, z},
                                      {side > 0 ? x_face + 15 : x_face, height, z + length},
                                      facade));
          z += length + rng.uniform(0, 4);
        }
        for (int c = 0; c < rng.uniform_int(1, 5); ++c) {
          const double cz = rng.uniform(4, 60), cx = side * (street_half - 1.1);
          if (!blocks_view(request, cx - 1, cx + 1, cz - 2.5, cz + 2.5))
            add_car(scene, rng, cx, cz, true);
        }
      }
      break;
    }
    case Environment::kPark: {
      scene.ground = {
          Material::kGrass, tint(rng, {0.16f, 0.3f, 0.09f}, 0.3), {0.25f, 0.35f, 0.12f}, 0.5};
      const int trees = rng.uniform_int(8, 25);
      for (int i = 0; i < trees; ++i) {
        const double x = rng.uniform(-40, 40), z = rng.uniform(3, 90);
        if (blocks_view(request, x - 2.5, x + 2.5, z - 2.5, z + 2.5)) continue;
        add_tree(scene, rng, x, z);
      }
      // A tree line on the horizon.
      for (double x = -120; x < 120; x += rng.uniform(6, 14))
        add_tree(scene, rng, x, rng.uniform(100, 130));
      SurfaceStyle path{Material::kSidewalk, tint(rng, {0.5f, 0.45f, 0.38f}, 0.2), grey(0.35),
                        100.0};
      const double px = rng.uniform(-6, 6);
      scene.objects.push_back(box({px - 1.2, 0, -5}, {px + 1.2, 0.02, 140}, path));
      break;
    }
    case Environment::kParkingLot: {
      scene.ground = {Material::kAsphalt, tint(rng, grey(rng.uniform(0.15, 0.28)), 0.1), grey(0.85),
                      rng.uniform(2.4, 2.8)};
      for (int row = 0; row < 6; ++row) {
        const double z = 6 + row * rng.uniform(8, 12);
        for (int stall = -8; stall <= 8; ++stall) {
          if (!rng.bernoulli(0.55)) continue;
          const double x = stall * scene.ground.scale_m;
          if (blocks_view(request, x - 1.5, x + 1.5, z - 3, z + 3)) continue;
          add_car(scene, rng, x, z, true);
        }
      }
      for (double x = -80; x < 80; x += rng.uniform(12, 30)) {
        SurfaceStyle facade{Material::kFacade, tint(rng, grey(0.55), 0.4), grey(0.15),
                            rng.uniform(2.8, 3.6)};
        scene.objects.push_back(
            box({x, 0, 75}, {x + rng.uniform(10, 28), rng.uniform(5, 18), 90}, facade));
      }
      SurfaceStyle pole{Material::kConcrete, grey(0.5), grey(0.4), 1.0};
      for (int i = 0; i < rng.uniform_int(2, 6); ++i) {
        const double x = rng.uniform(-25, 25), z = rng.uniform(5, 60);
        if (!blocks_view(request, x - 0.3, x + 0.3, z - 0.3, z + 0.3)) {
          scene.objects.push_back(cylinder({x, 0, z}, 0.08, rng.uniform(5, 8), pole));
        }
      }
      break;
    }
  }
  return scene;
}

}  // namespace digfleet::synth
