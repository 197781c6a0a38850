#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "digfleet/interpreter/matcher.hpp"
#include "digfleet/interpreter/segmenter.hpp"
#include "digfleet/interpreter/vocabulary.hpp"
#include "digfleet/scenarios/scenario.hpp"
#include "digfleet/sim2d/map_io.hpp"

namespace digfleet::scenarios {

std::string_view fleet_kind_name(FleetKind kind) {
  return kind == FleetKind::kDirect ? "direct" : "dds";
}
std::optional<FleetKind> parse_fleet_kind(std::string_view name) {
  if (name == "dds") return FleetKind::kDds;
  if (name == "direct") return FleetKind::kDirect;
  return std::nullopt;
}

std::filesystem::path default_model_file() {
  return DIGFLEET_SCENARIOS_DEFAULT_MODEL;
}
std::filesystem::path default_detector_file() {
  return DIGFLEET_SCENARIOS_DEFAULT_DETECTOR;
}
std::filesystem::path default_grammar_file() {
  return DIGFLEET_SCENARIOS_DEFAULT_GRAMMAR;
}

namespace {

// Parse failures travel as an exception inside this file only; parse_scenario converts it once.
struct ParseFailure {
  std::string message;
};

std::string known_gestures() {
  std::string out;
  for (int id = 0; id < interpreter::kGestureCount; ++id) {
    if (!out.empty()) out += ", ";
    out += interpreter::gesture_name(id);
  }
  return out;
}

class Loader {
 public:
  Loader(const std::string& text, const std::filesystem::path& source, const LoadOptions& options)
      : text_(text), source_(source), options_(options) {}

  Scenario load() {
    const YAML::Node root = YAML::Load(text_);
    Scenario s;
    s.file = source_;
    expect_map(root, "scenario",
               {"name",       "description", "seed",          "duration_s", "end_after_script_s",
                "map",        "grammar",     "model",         "detector",   "environment",
                "lighting",   "clutter",     "degradation",   "sensor",     "camera_shake",
                "recognizer", "fusion",      "moving_camera", "segmenter",  "robots",
                "people",     "script",      "expect",        "fleet"});
    s.name = text(required(root, "name", "scenario"), "name");
    if (s.name.empty()) fail(root["name"], "name", "must not be empty");
    s.description = text(root["description"], "description");
    if (root["seed"])
      s.seed = static_cast<std::uint64_t>(integer(root["seed"], "seed", 0, 1 << 30));
    if (root["duration_s"]) s.duration_s = positive(root["duration_s"], "duration_s");
    if (root["end_after_script_s"]) {
      s.end_after_script_s = non_negative(root["end_after_script_s"], "end_after_script_s");
    }
    load_map(root, s);
    s.grammar_file = file_field(root, "grammar", default_grammar_file());
    s.model_file =
        options_.model ? *options_.model : file_field(root, "model", default_model_file());
    s.detector_file = file_field(root, "detector", default_detector_file());
    load_conditions(root, s);
    if (const YAML::Node r = root["recognizer"]) {
      expect_map(r, "recognizer", {"stride", "window_frames", "threads", "average_windows"});
      if (r["stride"]) s.recognizer.stride = integer(r["stride"], "recognizer.stride", 1, 84);
      if (r["window_frames"]) {
        s.recognizer.window_frames =
            integer(r["window_frames"], "recognizer.window_frames", 8, 400);
      }
      if (r["threads"]) s.recognizer.threads = integer(r["threads"], "recognizer.threads", 1, 64);
      if (r["average_windows"]) {
        s.recognizer.average_windows =
            integer(r["average_windows"], "recognizer.average_windows", 1, 100);
      }
    }
    if (root["fleet"]) {
      s.fleet = choice<FleetKind>(root["fleet"], "fleet", parse_fleet_kind, "dds, direct");
    }
    if (const YAML::Node f = root["fusion"]) {
      expect_map(f, "fusion", {"reference_distance_m", "max_age_s"});
      if (f["reference_distance_m"]) {
        s.fusion.reference_distance_m =
            positive(f["reference_distance_m"], "fusion.reference_distance_m");
      }
      if (f["max_age_s"]) s.fusion.max_age_s = non_negative(f["max_age_s"], "fusion.max_age_s");
    }
    if (const YAML::Node m = root["moving_camera"]) {
      expect_map(m, "moving_camera",
                 {"max_moving_fraction", "moving_speed_mps", "moving_turn_rate_rps"});
      MovingCameraSettings& g = s.moving_camera;
      if (m["max_moving_fraction"]) {
        g.max_moving_fraction =
            non_negative(m["max_moving_fraction"], "moving_camera.max_moving_fraction");
      }
      if (m["moving_speed_mps"]) {
        g.moving_speed_mps = non_negative(m["moving_speed_mps"], "moving_camera.moving_speed_mps");
      }
      if (m["moving_turn_rate_rps"]) {
        g.moving_turn_rate_rps =
            non_negative(m["moving_turn_rate_rps"], "moving_camera.moving_turn_rate_rps");
      }
    }
    if (const YAML::Node g = root["segmenter"]) load_segmenter(g, s.segmenter);
    load_robots(required(root, "robots", "scenario"), s);
    load_people(root["people"], s);
    load_script(root["script"], s);
    load_expect(root["expect"], s);
    check_files(root, s);
    return s;
  }

 private:
  // The token segmenter's thresholds and timing (window_period_s follows from the recognizer).
  void load_segmenter(const YAML::Node& node, interpreter::SegmenterConfig& c) const {
    expect_map(node, "segmenter",
               {"enter_threshold", "exit_threshold", "enter_windows", "min_duration_s",
                "refractory_s", "stop_enter_threshold", "stop_enter_windows"});
    const auto real = [&](const char* key, double& value) {
      if (node[key]) value = number(node[key], std::string("segmenter.") + key);
    };
    const auto count = [&](const char* key, int& value) {
      if (node[key]) value = integer(node[key], std::string("segmenter.") + key, 1, 100);
    };
    real("enter_threshold", c.enter_threshold);
    real("exit_threshold", c.exit_threshold);
    count("enter_windows", c.enter_windows);
    real("min_duration_s", c.min_duration_s);
    real("refractory_s", c.refractory_s);
    real("stop_enter_threshold", c.stop_enter_threshold);
    count("stop_enter_windows", c.stop_enter_windows);
    if (const Status valid = interpreter::validate(c); !valid) {
      fail(node, "segmenter", valid.error().message);
    }
  }

  // ---- primitives -------------------------------------------------------------------------
  std::string at(const YAML::Node& node) const {
    std::string where = source_.string();
    const YAML::Mark mark = node.Mark();
    if (mark.line >= 0) {
      where += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    }
    return where;
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& message) const {
    throw ParseFailure{at(node) + ": " + field + ": " + message};
  }
  void expect_map(const YAML::Node& node, const std::string& field,
                  const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, field, "expected a mapping");
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.contains(key)) fail(kv.first, field, "unknown field '" + key + "'");
    }
  }
  YAML::Node required(const YAML::Node& parent, const char* key, const std::string& field) const {
    const YAML::Node node = parent[key];
    if (!node) fail(parent, field, std::string("missing field '") + key + "'");
    return node;
  }
  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(node, field, "expected a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(node, field, "must be finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
  }
  double positive(const YAML::Node& node, const std::string& field) const {
    const double v = number(node, field);
    if (!(v > 0)) fail(node, field, "must be positive, is " + node.Scalar());
    return v;
  }
  double non_negative(const YAML::Node& node, const std::string& field) const {
    const double v = number(node, field);
    if (v < 0) fail(node, field, "must not be negative, is " + node.Scalar());
    return v;
  }
  int integer(const YAML::Node& node, const std::string& field, int lo, int hi) const {
    const double v = number(node, field);
    if (v != std::floor(v) || v < lo || v > hi) {
      fail(node, field,
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               node.Scalar());
    }
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& node, const std::string& field) const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, field, "expected true or false, got '" + node.Scalar() + "'");
    }
  }
  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node) return {};
    if (!node.IsScalar()) fail(node, field, "expected a string");
    return node.Scalar();
  }
  std::vector<double> numbers(const YAML::Node& node, const std::string& field,
                              std::size_t count) const {
    if (!node.IsSequence() || node.size() != count) {
      fail(node, field, "expected a list of " + std::to_string(count) + " numbers");
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(number(node[i], field));
    return out;
  }
  Vec2 point(const YAML::Node& node, const std::string& field) const {
    const auto v = numbers(node, field, 2);
    return {v[0], v[1]};
  }
  Pose2D pose(const YAML::Node& node, const std::string& field) const {
    const auto v = numbers(node, field, 3);
    return {v[0], v[1], v[2]};
  }
  int gesture(const YAML::Node& node, const std::string& field) const {
    const std::string name = text(node, field);
    const auto id = interpreter::gesture_id(name);
    if (!id) fail(node, field, "unknown gesture '" + name + "' (known: " + known_gestures() + ")");
    return *id;
  }
  template <typename F>
  void for_each_item(const YAML::Node& list, const std::string& field, F&& f) const {
    if (!list) return;
    if (!list.IsSequence()) fail(list, field, "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) f(list[i], field + "[" + std::to_string(i) + "]");
  }
  std::filesystem::path resolve(const std::string& path) const {
    const std::filesystem::path p(path);
    if (p.is_absolute() || source_.empty()) return p;
    return source_.parent_path() / p;
  }
  std::filesystem::path file_field(const YAML::Node& root, const char* key,
                                   const std::filesystem::path& fallback) const {
    if (!root[key]) return fallback;
    const std::string value = text(root[key], key);
    if (value.empty()) fail(root[key], key, "must not be empty");
    return resolve(value);
  }
  template <typename Enum, typename Parse>
  Enum choice(const YAML::Node& node, const std::string& field, Parse parse,
              const std::string& known) const {
    const std::string value = text(node, field);
    const auto parsed = parse(value);
    if (!parsed) fail(node, field, "unknown value '" + value + "' (known: " + known + ")");
    return *parsed;
  }

  // ---- sections ---------------------------------------------------------------------------
  void load_map(const YAML::Node& root, Scenario& s) {
    const YAML::Node node = required(root, "map", "scenario");
    Result<sim2d::MapFile> parsed = Error{};
    if (node.IsScalar()) {
      s.map_file = resolve(node.Scalar());
      if (!std::filesystem::exists(s.map_file)) {
        fail(node, "map", "map file not found: " + s.map_file.string());
      }
      parsed = sim2d::load_map_file(s.map_file);
    } else {
      if (!node.IsMap()) fail(node, "map", "expected a file name or a mapping");
      // map_io parses the inline section from the scenario's own text with everything else
      // blanked out, so that its errors carry the scenario file's lines and columns.
      const std::size_t begin = static_cast<std::size_t>(std::max(0, node.Mark().pos));
      std::size_t end = text_.size();
      for (const auto& kv : root) {
        const int pos = kv.first.Mark().pos;
        if (pos > static_cast<int>(begin)) end = std::min(end, static_cast<std::size_t>(pos));
      }
      std::string section = text_;
      for (std::size_t i = 0; i < section.size(); ++i) {
        if ((i < begin || i >= end) && section[i] != '\n') section[i] = ' ';
      }
      parsed = sim2d::parse_map_file(section, source_.string());
    }
    if (!parsed) throw ParseFailure{parsed.error().message};
    s.map = parsed.value().map;
    map_placements_ = parsed.value();
  }

  void load_conditions(const YAML::Node& root, Scenario& s) const {
    const std::string levels = "none, mild, moderate, severe";
    if (root["environment"]) {
      s.environment =
          choice<synth::Environment>(root["environment"], "environment", synth::parse_environment,
                                     "indoor-room, corridor, street, park, parking-lot");
    }
    if (root["lighting"]) {
      s.conditions.lighting =
          choice<synth::Lighting>(root["lighting"], "lighting", synth::parse_lighting,
                                  "indoor-controlled, bright-sunlight, overcast, sudden-change");
    }
    if (root["clutter"]) {
      s.conditions.clutter =
          choice<synth::Level>(root["clutter"], "clutter", synth::parse_level, levels);
    }
    if (root["degradation"]) {
      s.conditions.degradation =
          choice<synth::Level>(root["degradation"], "degradation", synth::parse_level, levels);
    }
    if (root["sensor"]) {
      s.conditions.sensor =
          choice<synth::Level>(root["sensor"], "sensor", synth::parse_level, levels);
    }
    if (root["camera_shake"])
      s.conditions.camera_shake = boolean(root["camera_shake"], "camera_shake");
  }

  const sim2d::Placement2D* map_placement(const std::vector<sim2d::Placement2D>& list,
                                          const std::string& name) const {
    for (const auto& p : list) {
      if (p.name == name) return &p;
    }
    return nullptr;
  }

  void load_camera(const YAML::Node& node, const std::string& field, RobotSpec& robot) const {
    robot.camera.fps = 21.0;  // the recognizer's training frame rate
    if (!node) return;
    if (node.IsScalar() && node.Scalar() == "none") {
      robot.has_camera = false;
      return;
    }
    expect_map(node, field,
               {"height_m", "pitch_deg", "fov_deg", "width_px", "height_px", "fps", "max_range_m"});
    sim2d::RobotCameraConfig& c = robot.camera;
    if (node["height_m"]) c.height_m = positive(node["height_m"], field + ".height_m");
    if (node["pitch_deg"])
      c.pitch_rad = number(node["pitch_deg"], field + ".pitch_deg") * std::numbers::pi / 180;
    if (node["fov_deg"]) c.horizontal_fov_deg = positive(node["fov_deg"], field + ".fov_deg");
    if (c.horizontal_fov_deg >= 180) fail(node["fov_deg"], field + ".fov_deg", "must be below 180");
    if (node["width_px"]) c.width_px = integer(node["width_px"], field + ".width_px", 16, 4096);
    if (node["height_px"]) c.height_px = integer(node["height_px"], field + ".height_px", 16, 4096);
    if (node["fps"]) c.fps = positive(node["fps"], field + ".fps");
    if (node["max_range_m"]) c.max_range_m = positive(node["max_range_m"], field + ".max_range_m");
  }

  void load_robots(const YAML::Node& list, Scenario& s) const {
    if (!list.IsSequence() || list.size() == 0) fail(list, "robots", "expected a non-empty list");
    std::set<std::string> names;
    for_each_item(list, "robots", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "pose", "radius", "max_speed", "camera"});
      RobotSpec r;
      r.name = text(required(n, "name", field), field + ".name");
      if (r.name.empty()) fail(n["name"], field + ".name", "must not be empty");
      if (!names.insert(r.name).second)
        fail(n["name"], field + ".name", "duplicate robot '" + r.name + "'");
      r.line = n.Mark().line + 1;
      const YAML::Node pose_given = n["pose"];
      const YAML::Node& pose_node = pose_given ? pose_given : n;
      if (pose_given) {
        r.pose = pose(pose_given, field + ".pose");
      } else if (const auto* p = map_placement(map_placements_.robots, r.name)) {
        r.pose = p->pose;
      } else {
        fail(n, field + ".pose", "missing, and the map places no robot '" + r.name + "'");
      }
      if (n["radius"]) r.body.radius = positive(n["radius"], field + ".radius");
      if (n["max_speed"]) {
        r.body.max_speed = positive(n["max_speed"], field + ".max_speed");
        r.body.max_wheel_speed = std::max(r.body.max_wheel_speed, r.body.max_speed);
      }
      load_camera(n["camera"], field + ".camera", r);
      const std::string what = "robot '" + r.name + "'";
      if (const Status st =
              sim2d::check_placement(s.map, {r.pose.x, r.pose.y}, r.body.radius, what);
          !st) {
        fail(pose_node, field + ".pose", st.error().message);
      }
      for (const RobotSpec& other : s.robots) {
        if (std::hypot(other.pose.x - r.pose.x, other.pose.y - r.pose.y) <
            other.body.radius + r.body.radius) {
          fail(pose_node, field + ".pose", what + " overlaps robot '" + other.name + "'");
        }
      }
      s.robots.push_back(r);
    });
  }

  const RobotSpec* robot_named(const Scenario& s, const std::string& name) const {
    for (const auto& r : s.robots) {
      if (r.name == name) return &r;
    }
    return nullptr;
  }
  bool person_named(const Scenario& s, const std::string& name) const {
    return std::any_of(s.people.begin(), s.people.end(),
                       [&](const PersonSpec& p) { return p.name == name; });
  }

  void load_people(const YAML::Node& list, Scenario& s) const {
    std::set<std::string> names;
    for_each_item(list, "people", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"name", "pose", "place", "performer", "radius", "route", "loop"});
      PersonSpec p;
      p.name = text(required(n, "name", field), field + ".name");
      if (p.name.empty()) fail(n["name"], field + ".name", "must not be empty");
      if (!names.insert(p.name).second)
        fail(n["name"], field + ".name", "duplicate person '" + p.name + "'");
      p.line = n.Mark().line + 1;
      if (n["radius"]) p.radius = positive(n["radius"], field + ".radius");
      if (n["performer"])
        p.performer_id = integer(n["performer"], field + ".performer", 0, 1000000);
      if (n["loop"]) p.loop = boolean(n["loop"], field + ".loop");
      if (const YAML::Node place = n["place"]) {
        expect_map(place, field + ".place", {"facing", "distance_m"});
        RelativePlacement rel;
        rel.robot = text(required(place, "facing", field + ".place"), field + ".place.facing");
        const RobotSpec* robot = robot_named(s, rel.robot);
        if (!robot) fail(place["facing"], field + ".place.facing", "no robot '" + rel.robot + "'");
        if (!robot->has_camera)
          fail(place["facing"], field + ".place.facing", "robot '" + rel.robot + "' has no camera");
        const auto range = numbers(required(place, "distance_m", field + ".place"),
                                   field + ".place.distance_m", 2);
        if (!(range[0] > 0) || range[1] < range[0]) {
          fail(place["distance_m"], field + ".place.distance_m",
               "expected [min, max] with 0 < min <= max");
        }
        rel.min_distance_m = range[0];
        rel.max_distance_m = range[1];
        p.place = rel;
      } else if (n["pose"]) {
        p.pose = pose(n["pose"], field + ".pose");
      } else if (const auto* m = map_placement(map_placements_.people, p.name)) {
        p.pose = m->pose;
      } else {
        fail(n, field + ".pose", "missing, and the map places no person '" + p.name + "'");
      }
      if (!p.place) {
        const std::string what = "person '" + p.name + "'";
        if (const Status st = sim2d::check_placement(s.map, {p.pose.x, p.pose.y}, p.radius, what);
            !st) {
          fail(n["pose"] ? n["pose"] : n, field + ".pose", st.error().message);
        }
      }
      for_each_item(n["route"], field + ".route", [&](const YAML::Node& w, const std::string& wf) {
        expect_map(w, wf, {"to", "speed", "pause_s", "yaw"});
        sim2d::Waypoint wp;
        wp.position = point(required(w, "to", wf), wf + ".to");
        if (w["speed"]) wp.speed = positive(w["speed"], wf + ".speed");
        if (w["pause_s"]) wp.pause_s = non_negative(w["pause_s"], wf + ".pause_s");
        if (w["yaw"]) wp.yaw = number(w["yaw"], wf + ".yaw");
        const std::string what = "waypoint of person '" + p.name + "'";
        if (const Status st = sim2d::check_placement(s.map, wp.position, p.radius, what); !st) {
          fail(w["to"], wf + ".to", st.error().message);
        }
        p.route.push_back(wp);
      });
      s.people.push_back(p);
    });
  }

  void load_script(const YAML::Node& node, Scenario& s) const {
    if (!node) return;
    if (node.IsMap()) {
      expect_map(node, "script", {"generate"});
      const YAML::Node g = required(node, "generate", "script");
      expect_map(g, "script.generate", {"person", "min", "max", "start_s", "pause_s"});
      GeneratedScript gen;
      gen.person = g["person"] ? text(g["person"], "script.generate.person")
                               : (s.people.empty() ? std::string() : s.people.front().name);
      if (!person_named(s, gen.person)) {
        fail(g["person"] ? g["person"] : g, "script.generate.person",
             "no person '" + gen.person + "'");
      }
      if (g["min"]) gen.min_length = integer(g["min"], "script.generate.min", 1, 12);
      if (g["max"]) gen.max_length = integer(g["max"], "script.generate.max", 1, 12);
      if (gen.max_length < gen.min_length) fail(g, "script.generate", "max is below min");
      if (g["start_s"]) gen.start_s = non_negative(g["start_s"], "script.generate.start_s");
      if (g["pause_s"]) gen.pause_s = non_negative(g["pause_s"], "script.generate.pause_s");
      s.generated = gen;
      return;
    }
    std::string person = s.people.empty() ? std::string() : s.people.front().name;
    for_each_item(node, "script", [&](const YAML::Node& n, const std::string& field) {
      expect_map(n, field, {"person", "gesture", "at_s", "pause_s"});
      ScriptStep step;
      if (n["person"]) person = text(n["person"], field + ".person");
      if (!person_named(s, person))
        fail(n["person"] ? n["person"] : n, field + ".person", "no person '" + person + "'");
      step.person = person;
      step.gesture = gesture(required(n, "gesture", field), field + ".gesture");
      if (n["at_s"]) step.at_s = non_negative(n["at_s"], field + ".at_s");
      if (n["pause_s"]) step.pause_s = non_negative(n["pause_s"], field + ".pause_s");
      step.line = n.Mark().line + 1;
      s.script.push_back(step);
    });
  }

  void load_expect(const YAML::Node& node, Scenario& s) const {
    if (!node) return;
    expect_map(node, "expect", {"tokens", "commands", "robots", "max_time_s", "max_collisions"});
    ExpectedOutcome& e = s.expect;
    if (const YAML::Node t = node["tokens"]) {
      e.tokens.emplace();
      for_each_item(t, "expect.tokens", [&](const YAML::Node& n, const std::string& field) {
        e.tokens->push_back(gesture(n, field));
      });
    }
    if (const YAML::Node c = node["commands"]) {
      e.commands.emplace();
      for_each_item(c, "expect.commands", [&](const YAML::Node& n, const std::string& field) {
        expect_map(n, field, {"action", "robot"});
        ExpectedCommand cmd;
        cmd.action = text(required(n, "action", field), field + ".action");
        cmd.robot = text(n["robot"], field + ".robot");
        if (!cmd.robot.empty() && !robot_named(s, cmd.robot)) {
          fail(n["robot"], field + ".robot", "no robot '" + cmd.robot + "'");
        }
        expected_actions_.push_back({cmd.action, n["action"], field + ".action"});
        e.commands->push_back(cmd);
      });
    }
    for_each_item(node["robots"], "expect.robots",
                  [&](const YAML::Node& n, const std::string& field) {
                    expect_map(n, field, {"name", "near", "within_m", "status"});
                    ExpectedRobot r;
                    r.name = text(required(n, "name", field), field + ".name");
                    if (!robot_named(s, r.name))
                      fail(n["name"], field + ".name", "no robot '" + r.name + "'");
                    if (n["near"]) r.near = point(n["near"], field + ".near");
                    if (n["within_m"]) r.within_m = positive(n["within_m"], field + ".within_m");
                    r.status = text(n["status"], field + ".status");
                    static const std::set<std::string> statuses = {"idle", "moving", "reached",
                                                                   "stopped", "failed"};
                    if (!r.status.empty() && !statuses.contains(r.status)) {
                      fail(n["status"], field + ".status",
                           "unknown status '" + r.status +
                               "' (known: idle, moving, reached, stopped, failed)");
                    }
                    e.robots.push_back(r);
                  });
    if (node["max_time_s"]) e.max_time_s = positive(node["max_time_s"], "expect.max_time_s");
    if (node["max_collisions"]) {
      e.max_collisions = integer(node["max_collisions"], "expect.max_collisions", 0, 1000000);
    }
  }

  void check_files(const YAML::Node& root, const Scenario& s) const {
    if (!options_.check_files) return;
    const auto where = [&](const char* key) -> std::string {
      return root[key] ? at(root[key]) : source_.string();
    };
    const auto missing = [&](const char* key, const std::filesystem::path& path, bool overridden) {
      if (std::filesystem::is_regular_file(path)) return;
      std::string how = overridden ? " (from --model)" : root[key] ? "" : " (the default)";
      throw ParseFailure{where(key) + ": " + key + ": file not found: " + path.string() + how};
    };
    const auto grammar = interpreter::load_compiled_grammar(s.grammar_file);
    if (!grammar) throw ParseFailure{where("grammar") + ": grammar: " + grammar.error().message};
    std::set<std::string> actions = {"stop", "cancel"};
    for (const auto& rule : grammar.value()->grammar().rules) actions.insert(rule.action);
    for (const auto& [action, node, field] : expected_actions_) {
      if (!actions.contains(action)) {
        fail(node, field,
             "action '" + action + "' is in no rule of grammar " + s.grammar_file.string());
      }
    }
    missing("model", s.model_file, options_.model.has_value());
    missing("detector", s.detector_file, false);
  }

  std::string text_;
  std::filesystem::path source_;
  LoadOptions options_;
  sim2d::MapFile map_placements_;
  struct ActionUse {
    std::string action;
    YAML::Node node;
    std::string field;
  };
  mutable std::vector<ActionUse> expected_actions_;
};

}  // namespace

Result<Scenario> parse_scenario(const std::string& yaml_text, const std::filesystem::path& source,
                                const LoadOptions& options) {
  try {
    Loader loader(yaml_text, source, options);
    return loader.load();
  } catch (const ParseFailure& failure) {
    return Error{failure.message};
  } catch (const YAML::Exception& e) {
    return Error{source.string() + ":" + std::to_string(e.mark.line + 1) + ":" +
                 std::to_string(e.mark.column + 1) + ": " + e.msg};
  }
}

Result<Scenario> load_scenario(const std::filesystem::path& file, const LoadOptions& options) {
  std::ifstream in(file);
  if (!in) return Error{file.string() + ": cannot open the scenario file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), file, options);
}

}  // namespace digfleet::scenarios
