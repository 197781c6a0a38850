#include <gtest/gtest.h>

#include <algorithm>

#include "digfleet/scenarios/scenario.hpp"
#include "test_files.hpp"

namespace digfleet::scenarios {
namespace {

using testing::TempDir;

// A minimal valid scenario; `model: model.pt` lies beside it in the temporary folder.
const char* kMinimal = R"(name: minimal
model: model.pt
map:
  bounds: {min: [0, 0], max: [20, 10]}
  walls:
    - {name: north, from: [0, 8], to: [20, 8], thickness: 0.2}
robots:
  - {name: r1, pose: [2, 5, 0]}
people:
  - {name: user, pose: [12, 5, 3.14159]}
script:
  - {person: user, gesture: beckoning, at_s: 1}
  - {gesture: thumbs-up}
)";

Result<Scenario> parse_in(const TempDir& dir, const std::string& text) {
  dir.write("model.pt", "stand-in");
  const auto file = dir.write("s.yaml", text);
  return load_scenario(file);
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ScenarioLoader, MinimalScenarioLoadsWithDefaultsAndRelativeModelPath) {
  TempDir dir;
  const Result<Scenario> s = parse_in(dir, kMinimal);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->name, "minimal");
  EXPECT_EQ(s->model_file, dir.path() / "model.pt");
  EXPECT_EQ(s->grammar_file, default_grammar_file());
  ASSERT_EQ(s->robots.size(), 1u);
  EXPECT_DOUBLE_EQ(s->robots[0].camera.fps, 21.0);
  EXPECT_TRUE(s->robots[0].has_camera);
  ASSERT_EQ(s->script.size(), 2u);
  EXPECT_EQ(s->script[1].person, "user");
  EXPECT_EQ(s->script[1].gesture, 9);  // thumbs-up
  EXPECT_DOUBLE_EQ(s->script[1].pause_s, 1.5);
  EXPECT_EQ(s->recognizer.stride, 4);
  EXPECT_DOUBLE_EQ(s->moving_camera.max_moving_fraction, 0.1);
  EXPECT_EQ(s->map.walls.size(), 1u);
  EXPECT_EQ(s->fleet, FleetKind::kDds);
}

TEST(ScenarioLoader, FleetFieldSelectsTheDirectDriver) {
  TempDir dir;
  const Result<Scenario> s =
      parse_in(dir, replace(kMinimal, "name: minimal\n", "name: minimal\nfleet: direct\n"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->fleet, FleetKind::kDirect);
  EXPECT_EQ(fleet_kind_name(s->fleet), "direct");
  EXPECT_EQ(parse_fleet_kind("dds"), FleetKind::kDds);
  EXPECT_FALSE(parse_fleet_kind("DDS").has_value());
}

struct BadCase {
  const char* name;
  const char* from;
  const char* to;
  const char* message;  // after "<dir>/s.yaml:"
};

class RejectedScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(RejectedScenario, NamesFileLineAndField) {
  TempDir dir;
  const BadCase& c = GetParam();
  const Result<Scenario> s = parse_in(dir, replace(kMinimal, c.from, c.to));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, (dir.path() / "s.yaml").string() + ":" + c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Table, RejectedScenario,
    ::testing::Values(
        BadCase{"UnknownKey", "name: minimal\n", "name: minimal\ncolour: red\n",
                "2:1: scenario: unknown field 'colour'"},
        BadCase{"UnknownRobotKey", "{name: r1, pose: [2, 5, 0]}",
                "{name: r1, pose: [2, 5, 0], wheels: 3}",
                "8:33: robots[0]: unknown field 'wheels'"},
        BadCase{
            "RobotInsideWall", "{name: r1, pose: [2, 5, 0]}", "{name: r1, pose: [2, 8, 0]}",
            "8:22: robots[0].pose: robot 'r1' at (2, 8) is inside wall 'north' (clearance -0.1 m, "
            "footprint radius 0.3 m)"},
        BadCase{
            "UnknownGesture", "gesture: beckoning", "gesture: waving",
            "12:29: script[0].gesture: unknown gesture 'waving' (known: go-back, go-up, go-down, "
            "move-right, move-left, turn-around, beckoning, follow-me, pointing, thumbs-up, "
            "thumbs-down, stop, null)"},
        BadCase{"UnknownPerson", "{person: user, gesture", "{person: bob, gesture",
                "12:14: script[0].person: no person 'bob'"},
        BadCase{"InlineMapError", "thickness: 0.2}", "thickness: -1}",
                "6:7: walls[0] ('north'): thickness must be positive"},
        BadCase{"BadLevel", "name: minimal\n", "name: minimal\nclutter: heavy\n",
                "2:10: clutter: unknown value 'heavy' (known: none, mild, moderate, severe)"},
        BadCase{"UnknownFleet", "name: minimal\n", "name: minimal\nfleet: ros\n",
                "2:8: fleet: unknown value 'ros' (known: dds, direct)"},
        BadCase{"NegativeDuration", "name: minimal\n", "name: minimal\nduration_s: -3\n",
                "2:13: duration_s: must be positive, is -3"},
        BadCase{"UnknownSegmenterKey", "name: minimal\n",
                "name: minimal\nsegmenter: {stop_threshold: 0.7}\n",
                "2:13: segmenter: unknown field 'stop_threshold'"},
        BadCase{"SegmenterThresholdAboveOne", "name: minimal\n",
                "name: minimal\nsegmenter: {stop_enter_threshold: 1.5}\n",
                "2:12: segmenter: segmenter.stop_enter_threshold must be in [0, 1]"},
        BadCase{"SegmenterWindowsNotAnInteger", "name: minimal\n",
                "name: minimal\nsegmenter: {stop_enter_windows: 1.5}\n",
                "2:33: segmenter.stop_enter_windows: expected an integer in [1, 100], got 1.5"},
        BadCase{"ZeroAverageWindows", "name: minimal\n",
                "name: minimal\nrecognizer: {average_windows: 0}\n",
                "2:31: recognizer.average_windows: expected an integer in [1, 100], got 0"},
        BadCase{"UnknownMovingCameraKey", "name: minimal\n",
                "name: minimal\nmoving_camera: {speed: 0.1}\n",
                "2:17: moving_camera: unknown field 'speed'"},
        BadCase{"NegativeMovingFraction", "name: minimal\n",
                "name: minimal\nmoving_camera: {max_moving_fraction: -0.5}\n",
                "2:38: moving_camera.max_moving_fraction: must not be negative, is -0.5"},
        BadCase{"MissingRobots", "robots:\n  - {name: r1, pose: [2, 5, 0]}\n", "",
                "1:1: scenario: missing field 'robots'"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(ScenarioLoader, SegmenterFieldsReplaceTheDefaultsTheyName) {
  TempDir dir;
  const Result<Scenario> s = parse_in(
      dir,
      replace(kMinimal, "name: minimal\n",
              "name: minimal\nsegmenter: {stop_enter_threshold: 0.8, stop_enter_windows: 2}\n"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_DOUBLE_EQ(s->segmenter.stop_enter_threshold, 0.8);
  EXPECT_EQ(s->segmenter.stop_enter_windows, 2);
  EXPECT_DOUBLE_EQ(s->segmenter.enter_threshold, interpreter::SegmenterConfig{}.enter_threshold);
}

TEST(ScenarioLoader, RecognizerAverageWindowsIsReadAndDefaultsToEight) {
  TempDir dir;
  const Result<Scenario> plain = parse_in(dir, kMinimal);
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  EXPECT_EQ(plain->recognizer.average_windows, 8);
  const Result<Scenario> s = parse_in(
      dir,
      replace(kMinimal, "name: minimal\n", "name: minimal\nrecognizer: {average_windows: 5}\n"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->recognizer.average_windows, 5);
}

TEST(ScenarioLoader, ExpectedActionMustBeInTheGrammar) {
  TempDir dir;
  const Result<Scenario> s =
      parse_in(dir, replace(kMinimal, "script:", "expect: {commands: [{action: fly}]}\nscript:"));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, (dir.path() / "s.yaml").string() +
                                   ":11:30: expect.commands[0].action: action 'fly' is in no rule "
                                   "of grammar " +
                                   default_grammar_file().string());
}

TEST(ScenarioLoader, MissingModelFileIsRejectedWithTheModelField) {
  TempDir dir;
  const auto file = dir.write("s.yaml", kMinimal);  // no model.pt written
  const Result<Scenario> s = load_scenario(file);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message,
            file.string() + ":2:8: model: file not found: " + (dir.path() / "model.pt").string());
}

TEST(ScenarioLoader, MissingMapFileIsRejectedWithTheMapField) {
  TempDir dir;
  dir.write("model.pt", "stand-in");
  std::string text = kMinimal;
  const auto begin = text.find("map:");
  const auto end = text.find("robots:");
  text.replace(begin, end - begin, "map: nowhere.yaml\n");
  const auto file = dir.write("s.yaml", text);
  const Result<Scenario> s = load_scenario(file);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, file.string() + ":3:6: map: map file not found: " +
                                   (dir.path() / "nowhere.yaml").string());
}

TEST(ScenarioLoader, ModelOverrideReplacesTheScenarioModel) {
  TempDir dir;
  const auto other = dir.write("other.pt", "x");
  const auto file = dir.write("s.yaml", kMinimal);
  LoadOptions options;
  options.model = other;
  const Result<Scenario> s = load_scenario(file, options);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->model_file, other);
}

TEST(ScenarioLoader, RobotPoseDefaultsToTheMapFilePlacement) {
  TempDir dir;
  dir.write("model.pt", "x");
  const auto file = dir.write("s.yaml", "name: m\nmodel: model.pt\nmap: " DIGFLEET_SIM2D_MAPS_DIR
                                        "/hospital_corridor.yaml\nrobots: [{name: r2}]\n");
  const Result<Scenario> s = load_scenario(file);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_NEAR(s->robots[0].pose.x, 28.5, 1e-12);
  EXPECT_NEAR(s->robots[0].pose.yaw, 3.14159, 1e-12);
}

// The contract every library scenario keeps: it loads and validates, has a description, and
// states an expected outcome.
std::vector<std::filesystem::path> scenario_files() {
  std::vector<std::filesystem::path> out;
  for (const char* dir : {DIGFLEET_SCENARIO_LIBRARY_DIR, DIGFLEET_SCENARIO_EVAL_DIR}) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ScenarioLibrary, HasAtLeastEightScenarios) {
  int library = 0;
  for (const auto& f : scenario_files()) library += f.parent_path().filename() == "library";
  EXPECT_GE(library, 8);
}

TEST(ScenarioLibrary, EveryScenarioLoadsValidatesAndDescribesItself) {
  TempDir dir;
  LoadOptions options;
  // Until the shipped model is in models/, the model check uses a stand-in file.
  if (!std::filesystem::exists(default_model_file())) options.model = dir.write("model.pt", "x");
  for (const auto& file : scenario_files()) {
    SCOPED_TRACE(file.string());
    const Result<Scenario> s = load_scenario(file, options);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_FALSE(s->description.empty());
    EXPECT_FALSE(s->name.empty());
    EXPECT_TRUE(s->expect.commands.has_value() || s->generated.has_value());
    if (!options.model) {
      EXPECT_EQ(std::filesystem::weakly_canonical(s->model_file), default_model_file());
    }
  }
}

}  // namespace
}  // namespace digfleet::scenarios
