#pragma once
// The scenario: a world (map, robots with cameras, people with routes and performer traits), the
// viewing conditions, the gesture script, the grammar, the model and the expected outcome.
// load_scenario() reads the YAML form and validates everything before anything runs: unknown
// keys, robots or people inside a wall, gesture names, missing map, grammar or model files.
// Errors read "FILE:LINE:COLUMN: FIELD: what is wrong" (the map's own errors keep map_io's form).
//
// Format (metres, seconds, radians; paths are relative to the scenario file):
//   name: hospital-call-and-return
//   description: a person calls a robot from 20 m and sends it back
//   seed: 1                       # scene noise, generated scripts, planner
//   duration_s: 60                # the run ends here at the latest
//   end_after_script_s: 20        # optional: ... or this long after the last gesture ends
//   map: ../../sim2d/maps/hospital_corridor.yaml     # or an inline mapping (map_io's format)
//   grammar: ../../interpreter/grammars/assistive.gram   # default: the assistive grammar
//   model: ../../models/dignet.pt                        # default: the shipped model
//   environment: corridor         # synth environment of the robot cameras' backdrop
//   lighting: indoor-controlled   # indoor-controlled | bright-sunlight | overcast | sudden-change
//   clutter: none                 # none | mild | moderate | severe (also degradation, sensor)
//   recognizer: {stride: 4, window_frames: 84, threads: 1, average_windows: 8}
//   fusion: {reference_distance_m: 15, max_age_s: 0.3}
//   moving_camera: {max_moving_fraction: 0.1, moving_speed_mps: 0.05, moving_turn_rate_rps: 0.1}
//   segmenter: {stop_enter_threshold: 0.5, stop_enter_windows: 1}   # any SegmenterConfig field
//                                 # but window_period_s (segmenter.hpp; the defaults there)
//   fleet: dds                    # dds (coordinator + agents over DDS, default) | direct
//   robots:
//     - name: r1
//       pose: [1.5, 5, 0]         # default: the map's placement of the same name
//       radius: 0.3
//       max_speed: 1.0
//       camera: {height_m: 1.0, fov_deg: 60, width_px: 640, height_px: 480, fps: 21,
//                max_range_m: 60}                 # or camera: none
//   people:
//     - name: patient
//       pose: [21.5, 5, 3.14159]  # or place: {facing: r1, distance_m: [2, 30]} (per seed)
//       performer: 3              # synth performer id (appearance, height, handedness)
//       radius: 0.3
//       route: [{to: [25, 5], speed: 1.0, pause_s: 2, yaw: 3.14}]
//       loop: false
//   script:                       # a list of steps, or one `generate:` mapping
//     - {person: patient, gesture: beckoning, at_s: 2}    # at_s: absolute start
//     - {gesture: thumbs-up, pause_s: 1.5}                # pause_s: after the previous ends
//   # script: {generate: {person: patient, min: 3, max: 5, start_s: 2, pause_s: 1.5}}
//   expect:
//     tokens: [beckoning, thumbs-up]   # default: the script's gestures
//     commands: [{action: approach, robot: r1}]   # default for generated scripts: the rule's
//     robots: [{name: r1, near: [20.5, 5], within_m: 1.0, status: reached}]
//     max_time_s: 60
//     max_collisions: 0

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/segmenter.hpp"
#include "digfleet/scenarios/moving_camera.hpp"
#include "digfleet/sim2d/camera.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::scenarios {

struct RobotSpec {
  std::string name;
  Pose2D pose;                      // m, m, rad
  sim2d::RobotConfig body;          // footprint radius, speed limits
  bool has_camera = true;           // false: `camera: none`
  sim2d::RobotCameraConfig camera;  // environment and conditions come from the scenario
  int line = 0;                     // 1-based line in the scenario file
};

// Placement relative to a robot, drawn per seed: on the robot's optical axis, facing it.
struct RelativePlacement {
  std::string robot;
  double min_distance_m = 2.0;   // m
  double max_distance_m = 30.0;  // m
};

struct PersonSpec {
  std::string name;
  Pose2D pose;                             // m, m, rad (ignored when `place` is set)
  std::optional<RelativePlacement> place;  // resolved by the runner for each seed
  int performer_id = 0;
  double radius = 0.25;  // m, body footprint
  std::vector<sim2d::Waypoint> route;
  bool loop = false;
  int line = 0;
};

struct ScriptStep {
  std::string person;          // default: the previous step's person, then the first person
  int gesture = 12;            // interpreter class id
  std::optional<double> at_s;  // s, absolute start; otherwise the previous end + pause_s
  double pause_s = 1.5;        // s of standing still after the previous gesture
  int line = 0;
};

// A random command of min..max gestures that the grammar accepts, drawn per seed.
struct GeneratedScript {
  std::string person;
  int min_length = 3;
  int max_length = 5;
  double start_s = 2.0;  // s, first gesture
  double pause_s = 1.5;  // s between gestures
};

struct ExpectedCommand {
  std::string action;  // the grammar action ("approach", "stop", ...)
  std::string robot;   // "" for any robot
};

struct ExpectedRobot {
  std::string name;
  std::optional<Vec2> near;  // m: ends within `within_m` of this point
  double within_m = 1.0;     // m
  std::string status;        // "" for any; otherwise idle | moving | reached | stopped | failed
};

struct ExpectedOutcome {
  std::optional<std::vector<int>> tokens;  // per scenario, in script order; default: the script's
  std::optional<std::vector<ExpectedCommand>> commands;  // in order; default: none checked
  std::vector<ExpectedRobot> robots;
  std::optional<double> max_time_s;  // s, the commands must all have happened by then
  int max_collisions = 0;
};

struct RecognizerSettings {
  int stride = 4;           // frames between recognition windows
  int window_frames = 84;   // n, frames per window
  int threads = 1;          // libtorch threads per recognizer
  int average_windows = 8;  // windows averaged (perception::RecognizerConfig::average_windows)
};

struct FusionSettings {
  double reference_distance_m = 15.0;  // m, a window at this distance weighs half of one at 0
  double max_age_s = 0.3;              // s, windows older than this are not fused
};

// Which fleet driver runs the robots (fleet_driver.hpp).
enum class FleetKind { kDds, kDirect };
std::string_view fleet_kind_name(FleetKind kind);  // "dds", "direct"
std::optional<FleetKind> parse_fleet_kind(std::string_view name);

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;  // the scenario file ("" when parsed from text)
  std::uint64_t seed = 1;
  double duration_s = 60.0;                  // s
  std::optional<double> end_after_script_s;  // s after the last scripted gesture ends
  MapDescription map;
  std::filesystem::path map_file;  // "" for an inline map
  std::filesystem::path grammar_file;
  std::filesystem::path model_file;
  std::filesystem::path detector_file;
  synth::Environment environment = synth::Environment::kCorridor;
  synth::Conditions conditions;
  RecognizerSettings recognizer;
  FusionSettings fusion;
  MovingCameraSettings moving_camera;      // moving_camera.hpp
  interpreter::SegmenterConfig segmenter;  // window_period_s is set from the stride and fps
  FleetKind fleet = FleetKind::kDds;
  std::vector<RobotSpec> robots;
  std::vector<PersonSpec> people;
  std::vector<ScriptStep> script;
  std::optional<GeneratedScript> generated;
  ExpectedOutcome expect;
};

struct LoadOptions {
  // Replaces the scenario's model (the `--model` flag; tests use an untrained model file).
  std::optional<std::filesystem::path> model;
  bool check_files = true;  // the grammar, model and detector files must exist
};

// The shipped defaults (absolute paths in the source tree).
std::filesystem::path default_model_file();
std::filesystem::path default_detector_file();
std::filesystem::path default_grammar_file();

Result<Scenario> parse_scenario(const std::string& yaml_text, const std::filesystem::path& source,
                                const LoadOptions& options = {});
Result<Scenario> load_scenario(const std::filesystem::path& file, const LoadOptions& options = {});

}  // namespace digfleet::scenarios
