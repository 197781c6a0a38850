#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <tuple>

#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/scenarios/runner.hpp"
#include "oracle.hpp"
#include "test_files.hpp"

namespace digfleet::scenarios {
namespace {

using testing::oracle_factory;
using testing::TempDir;

Scenario library(const std::string& name, const TempDir& dir) {
  LoadOptions options;
  if (!std::filesystem::exists(default_model_file())) options.model = dir.write("model.pt", "x");
  Result<Scenario> s = load_scenario(
      std::filesystem::path(DIGFLEET_SCENARIO_LIBRARY_DIR) / (name + ".yaml"), options);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return std::move(s.value());
}

// The DDS domain of the tests' fleets. Each fleet's participant is loopback-only with multicast
// off, no discovery peers and a partition unique to it, so tests running in parallel never meet.
constexpr std::uint32_t kDdsDomain = 37;

// `fleet` unset: the scenario's fleet driver (the DDS fleet unless it says `fleet: direct`).
RunResult run_with_oracle(const Scenario& s, std::optional<FleetKind> fleet = std::nullopt) {
  RunOptions options;
  options.recognizers = oracle_factory();
  options.render_pixels = false;
  options.fleet_kind = fleet;
  options.dds_fleet.domain = kDdsDomain;
  Result<RunResult> r = run_scenario(s, std::move(options));
  EXPECT_TRUE(r.ok()) << r.error().message;
  return std::move(r.value());
}

std::string failures(const RunResult& r) {
  std::string out;
  for (const auto& f : r.failed_checks) out += "\n  " + f;
  out += "\n  timeline:";
  for (const auto& e : r.timeline) {
    if (e.kind != "script")
      out += "\n    " + std::to_string(e.time_s) + " " + e.kind + " " + e.person + " " + e.robot +
             " " + e.text;
  }
  return out;
}

// Every library scenario reaches its expected outcome when recognition is exact: the chain after
// perception (fusion, segmenter, grammar, fleet, planner, controller, physics) does its part,
// through the DDS fleet (coordinator and agents) and through the direct driver.
class LibraryScenario : public ::testing::TestWithParam<std::tuple<const char*, FleetKind>> {};

TEST_P(LibraryScenario, RunsToItsExpectedOutcomeWithExactRecognition) {
  TempDir dir;
  const Scenario s = library(std::get<0>(GetParam()), dir);
  const RunResult r = run_with_oracle(s, std::get<1>(GetParam()));
  EXPECT_TRUE(r.summary.success) << failures(r);
  EXPECT_EQ(r.summary.collisions, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Library, LibraryScenario,
    ::testing::Combine(::testing::Values("hospital_call_and_return", "home_bring_and_return",
                                         "warehouse_stop_at_25m", "park_follow_me_sun",
                                         "two_users_own_robots", "three_robots_pointing",
                                         "lost_sight_half_sequence", "noisy_fog_passersby"),
                       ::testing::Values(FleetKind::kDds, FleetKind::kDirect)),
    [](const ::testing::TestParamInfo<LibraryScenario::ParamType>& info) {
      return std::string(std::get<0>(info.param)) + "_" +
             std::string(fleet_kind_name(std::get<1>(info.param)));
    });

TEST(Runner, CommandsGoThroughTheDdsCoordinatorByDefault) {
  TempDir dir;
  const Scenario s = library("warehouse_stop_at_25m", dir);
  ASSERT_EQ(s.fleet, FleetKind::kDds);
  const RunResult r = run_with_oracle(s);
  ASSERT_EQ(r.commands.size(), 2u) << failures(r);
  // The robots a command addressed come from the coordinator's events.
  EXPECT_EQ(r.commands[0].robots, (std::vector<std::string>{"r1"}));
  EXPECT_EQ(r.commands[1].robots, (std::vector<std::string>{"r1"}));
  auto logged = [&](const std::string& prefix) {
    return std::any_of(r.timeline.begin(), r.timeline.end(), [&](const TimelineEntry& e) {
      return e.kind == "fleet" && e.text.rfind(prefix, 0) == 0;
    });
  };
  // Only the coordinator and the agents over DDS produce these.
  EXPECT_TRUE(logged("robot-joined")) << failures(r);
  EXPECT_TRUE(logged("acknowledged")) << failures(r);
  EXPECT_TRUE(logged("stopped")) << failures(r);
}

TEST(Runner, StopInTheMiddleOfAMotionHaltsTheRobotAndNothingLaterRuns) {
  TempDir dir;
  const RunResult r = run_with_oracle(library("warehouse_stop_at_25m", dir));
  ASSERT_EQ(r.commands.size(), 2u) << failures(r);
  EXPECT_EQ(r.commands[0].action, "approach");
  EXPECT_EQ(r.commands[1].action, "stop");
  ASSERT_EQ(r.robots.size(), 1u);
  EXPECT_EQ(r.robots[0].status, "stopped");
  // Halted well short of the picker at x = 27 (the approach goal is x = 24).
  EXPECT_LT(r.robots[0].pose.x, 20.0);
  EXPECT_GT(r.robots[0].pose.x, 2.5);
  // The thumbs-up after the stop was recognized but started nothing.
  EXPECT_EQ(r.summary.recognized_tokens, (std::vector<int>{6, 9, 11, 9}));
  EXPECT_EQ(r.goals_reached, 0);
}

TEST(Runner, AMovingCameraCanHaltItsRobotButNotStartAMotion) {
  // The patient signs go-back, go-up, go-up, thumbs-up from 14 s on, while r1 drives towards
  // them (the approach is confirmed at about 8 s and takes 15 s): those windows come from a
  // moving camera, and no back_away may start from them.
  TempDir dir;
  Scenario s = library("hospital_call_and_return", dir);
  s.script[2].at_s = 14.0;
  s.expect.commands = std::vector<ExpectedCommand>{{"approach", "r1"}};
  s.expect.robots.clear();
  const RunResult gated = run_with_oracle(s);
  EXPECT_GT(gated.moving_windows, 0);
  ASSERT_EQ(gated.commands.size(), 1u) << failures(gated);
  EXPECT_EQ(gated.commands[0].action, "approach");
  // beckoning, thumbs-up, and the last thumbs-up alone, signed after r1 stopped: it confirms
  // nothing, since the go-back and go-ups before it came from the moving camera.
  EXPECT_EQ(gated.summary.recognized_tokens, (std::vector<int>{6, 9, 9}));
  // With the gate off the same windows make the command.
  s.moving_camera.max_moving_fraction = 1.0;
  const RunResult open = run_with_oracle(s);
  EXPECT_EQ(open.moving_windows, 0);
  ASSERT_EQ(open.commands.size(), 2u) << failures(open);
  EXPECT_EQ(open.commands[1].action, "back_away");
}

TEST(Runner, AGestureUnderWayKeepsThePendingSequenceAlive) {
  // Thumbs-up begins 4 s after beckoning ends, inside the grammar's 6 s timeout, but its token
  // comes at its end, more than 6 s after beckoning's: the sequence must still complete.
  TempDir dir;
  Scenario s = library("hospital_call_and_return", dir);
  s.script.resize(2);
  s.script[1].pause_s = 4.0;
  s.expect.commands = std::vector<ExpectedCommand>{{"approach", "r1"}};
  s.expect.robots.clear();
  const RunResult r = run_with_oracle(s);
  ASSERT_FALSE(r.commands.empty()) << failures(r);
  EXPECT_EQ(r.commands.front().action, "approach") << failures(r);
  for (const auto& e : r.timeline) EXPECT_EQ(e.text.find("timed out"), std::string::npos) << e.text;
}

TEST(Runner, FusionNamesEveryRobotThatSawTheGesture) {
  TempDir dir;
  const RunResult r = run_with_oracle(library("three_robots_pointing", dir));
  ASSERT_EQ(r.tokens.size(), 3u) << failures(r);
  EXPECT_EQ(r.tokens[1].robots, (std::vector<std::string>{"r1", "r2", "r3"}));
}

TEST(Runner, OnlyRobotsThatSeeSomebodyRenderFrames) {
  TempDir dir;
  // r2 has no camera; r1 sees the patient the whole run.
  const RunResult r = run_with_oracle(library("lost_sight_half_sequence", dir));
  // The nurse is out of sight for part of the run: fewer frames than 21 per simulated second.
  EXPECT_LT(r.frames_rendered, static_cast<int>(21 * r.summary.sim_time_s));
  EXPECT_GT(r.frames_rendered, 0);
}

class Golden : public ::testing::TestWithParam<FleetKind> {};

TEST_P(Golden, SameScenarioAndSeedGiveTheSameResultJsonAndWorldHash) {
  TempDir dir;
  const Scenario s = library("home_bring_and_return", dir);
  const RunResult a = run_with_oracle(s, GetParam());
  const RunResult b = run_with_oracle(s, GetParam());
  EXPECT_EQ(a.world_hash, b.world_hash);
  EXPECT_EQ(result_to_json(a, false), result_to_json(b, false));
  RunOptions other;
  other.recognizers = oracle_factory();
  other.render_pixels = false;
  other.seed = 99;
  other.fleet_kind = GetParam();
  other.dds_fleet.domain = kDdsDomain;
  Result<RunResult> c = run_scenario(s, std::move(other));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->summary.seed, 99u);
}

INSTANTIATE_TEST_SUITE_P(Runner, Golden, ::testing::Values(FleetKind::kDds, FleetKind::kDirect),
                         [](const ::testing::TestParamInfo<FleetKind>& info) {
                           return std::string(fleet_kind_name(info.param));
                         });

TEST(Runner, ResultJsonHasTheDesignKeysAndReadsBack) {
  TempDir dir;
  const RunResult r = run_with_oracle(library("home_bring_and_return", dir));
  const std::string json = result_to_json(r);
  for (const char* key : {"\"scenario\"", "\"expected_tokens\"", "\"recognized_tokens\"",
                          "\"sequence_correct\"", "\"commands\"", "\"goals_reached\"",
                          "\"collisions\"", "\"sim_time_s\"", "\"success\"", "\"timeline\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  const Result<RunSummary> back = summary_from_json(json, "r.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->recognized_tokens, r.summary.recognized_tokens);
  EXPECT_EQ(back->success, r.summary.success);
  EXPECT_EQ(back->matched_commands, 2);
}

TEST(Runner, GeneratedScriptRunsAndCountsAsOneSequence) {
  TempDir dir;
  LoadOptions options;
  options.model = dir.write("model.pt", "x");
  Result<Scenario> s = load_scenario(
      std::filesystem::path(DIGFLEET_SCENARIO_EVAL_DIR) / "generated_02-30m.yaml", options);
  ASSERT_TRUE(s.ok()) << s.error().message;
  const RunResult r = run_with_oracle(*s);
  EXPECT_GE(r.summary.expected_tokens.size(), 3u);
  EXPECT_TRUE(r.summary.sequence_correct) << failures(r);
  EXPECT_EQ(r.summary.expected_commands, 1);
  EXPECT_GE(r.summary.distance_m, 2.0);
  EXPECT_LE(r.summary.distance_m, 30.0);
}

// The shipped recognizer's plumbing: DiG-Net (an untrained model here) on rendered frames, small
// camera and window so that it stays short.
TEST(Runner, DigNetRecognizerReadsRenderedFramesOfTheWatchingRobotOnly) {
  TempDir dir;
  auto model = perception::GestureModel::create(perception::ModelConfig{}, 1);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const auto model_file = dir.path() / "untrained.pt";
  ASSERT_TRUE(model->save(model_file).ok());
  const auto file = dir.write("tiny.yaml", R"(name: tiny
duration_s: 3
map: {bounds: {min: [0, 0], max: [20, 10]}}
recognizer: {stride: 8, window_frames: 16}
robots:
  - {name: r1, pose: [2, 5, 0], camera: {width_px: 320, height_px: 240}}
  - {name: r2, pose: [2, 2, 3.14159], camera: {width_px: 320, height_px: 240}}
people:
  - {name: user, pose: [8, 5, 3.14159]}
script:
  - {person: user, gesture: beckoning, at_s: 0.5}
)");
  LoadOptions options;
  options.model = model_file;
  Result<Scenario> s = load_scenario(file, options);
  ASSERT_TRUE(s.ok()) << s.error().message;
  RunOptions run;
  run.dds_fleet.domain = kDdsDomain;
  Result<RunResult> r = run_scenario(*s, std::move(run));
  ASSERT_TRUE(r.ok()) << r.error().message;
  // r1 renders 21 frames a second for 3 s; r2 faces away and renders nothing.
  EXPECT_EQ(r->frames_rendered, 63);
  // Windows once 16 frames are in, then every 8: frames 16, 24, ..., 56.
  EXPECT_EQ(r->windows, 6);
}

TEST(LiveCamera, AMissingCameraIsAClearError) {
  const auto source = open_live_camera(97);
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message.rfind("--camera 97: camera 97: cannot open", 0), 0u)
      << source.error().message;
  EXPECT_NE(source.error().message.find("/dev/video97"), std::string::npos);
}

}  // namespace
}  // namespace digfleet::scenarios
