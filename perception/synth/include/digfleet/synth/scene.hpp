#pragma once
// Scenes and viewing conditions: where the performer stands (indoor rooms and corridors, outdoor
// streets, parks and parking lots, procedurally varied by a seed), the light, and the physical
// degradations at the levels of the paper's robustness tables.

#include <optional>
#include <string_view>
#include <vector>

#include "digfleet/synth/performer.hpp"

namespace digfleet::synth {

enum class Environment : int { kIndoorRoom, kCorridor, kStreet, kPark, kParkingLot };
inline constexpr int kEnvironmentCount = 5;
std::string_view environment_name(Environment environment);  // "indoor-room", ...
std::optional<Environment> parse_environment(std::string_view name);
bool is_indoor(Environment environment);

// The lighting conditions of the paper's table tab:combined_results, plus sudden changes
// (tab:noise_results).
enum class Lighting : int { kIndoorControlled, kBrightSunlight, kOvercast, kSuddenChange };
inline constexpr int kLightingCount = 4;
std::string_view lighting_name(Lighting lighting);  // "indoor-controlled", ...
std::optional<Lighting> parse_lighting(std::string_view name);

enum class Level : int { kNone, kMild, kModerate, kSevere };
inline constexpr int kLevelCount = 4;
std::string_view level_name(Level level);  // "none", "mild", "moderate", "severe"
std::optional<Level> parse_level(std::string_view name);

// Everything about a clip's look that is not the performer.
struct Conditions {
  Lighting lighting = Lighting::kIndoorControlled;
  Level clutter = Level::kNone;      // distractor people and objects, foliage, flicker
  Level degradation = Level::kNone;  // fog (Beer-Lambert), defocus, Gaussian and motion blur
  Level sensor = Level::kNone;       // shot and read noise, compression artefacts
  bool camera_shake = false;         // small per-frame jitter, as on a moving robot
};

// Physical parameters each level implies. Pure functions of the level.
struct DegradationParameters {
  double fog_beta_per_m = 0.0;     // extinction coefficient; visibility ~ 3.912 / beta
  double gaussian_sigma_px = 0.0;  // optical blur of the whole frame
  double focus_distance_m = 0.0;   // thin-lens focus; 0 = in focus everywhere
  double aperture_f_number = 2.0;
  int motion_blur_subframes = 1;   // sub-frame samples averaged over the exposure
  double exposure_fraction = 0.5;  // exposure time / frame period
};
DegradationParameters degradation_parameters(Level level);

struct SensorParameters {
  double read_noise = 0.0;  // standard deviation in linear units of full scale
  double shot_gain = 0.0;   // shot-noise variance per unit of linear signal
  int jpeg_quality = 0;     // 0: no compression artefacts
};
SensorParameters sensor_parameters(Level level);

enum class Material : int {
  kFloorTiles,
  kCarpet,
  kWallPaint,
  kAsphalt,
  kGrass,
  kFacade,
  kWood,
  kCarBody,
  kFoliage,
  kConcrete,
  kBark,
  kGlass,
  kSidewalk,
};

struct SurfaceStyle {
  Material material = Material::kConcrete;
  Rgb base{0.5f, 0.5f, 0.5f};
  Rgb accent{0.3f, 0.3f, 0.3f};
  double scale_m = 1.0;  // pattern period (tiles, windows, stalls)
};

// Axis-aligned box, sphere or vertical cylinder, in world metres.
struct SceneObject {
  enum class Shape { kBox, kSphere, kCylinder } shape = Shape::kBox;
  Vec3 min{0, 0, 0};  // box: corner; sphere/cylinder: min.y is the base for cylinders
  Vec3 max{0, 0, 0};  // box: opposite corner; cylinder: max.y is the top
  Vec3 centre{0, 0, 0};
  double radius_m = 0;
  SurfaceStyle style;
};

struct LightRig {
  Vec3 key_direction{0.3, 0.9, -0.3};  // towards the light (world, unit)
  double key_intensity = 0.6;
  double ambient = 0.5;
  Rgb key_colour{1.0f, 0.97f, 0.92f};
  Rgb ambient_colour{0.9f, 0.93f, 1.0f};
  double exposure = 1.0;
  double contrast = 1.0;      // < 1 compresses towards mid-grey (overcast)
  bool hard_shadows = false;  // cast shadows on the ground (sunlight)
  Rgb sky_zenith{0.3f, 0.5f, 0.85f};
  Rgb sky_horizon{0.7f, 0.8f, 0.9f};
  Rgb airlight{0.75f, 0.78f, 0.82f};  // the colour fog tends to (A in Beer-Lambert)
};

// A generated scene: ground and (indoors) walls and ceiling as planes, objects, light.
struct Scene {
  Environment environment = Environment::kIndoorRoom;
  std::uint64_t seed = 0;
  SurfaceStyle ground;
  bool has_walls = false;  // indoors: walls at x = +-half_width, back wall at z = depth
  double half_width_m = 5.0;
  double depth_m = 40.0;
  double ceiling_height_m = 3.0;
  SurfaceStyle walls;
  SurfaceStyle ceiling;
  std::vector<SceneObject> objects;
  LightRig light;
};

// Builds a scene of an environment from a seed. The corridor from the camera at the origin
// along +z to `keep_clear_until_m` and `keep_clear_half_width_m` either side of `clear_line_x`
// stays free of objects, so the performer standing there is never occluded.
struct SceneRequest {
  Environment environment = Environment::kIndoorRoom;
  Lighting lighting = Lighting::kIndoorControlled;
  std::uint64_t seed = 0;
  double keep_clear_until_m = 32.0;
  double keep_clear_half_width_m = 2.0;
  double clear_line_x = 0.0;
};
Scene make_scene(const SceneRequest& request);

// Lighting appropriate to an environment (sudden changes keep the environment's base light).
LightRig make_light_rig(Environment environment, Lighting lighting, std::uint64_t seed);

}  // namespace digfleet::synth
