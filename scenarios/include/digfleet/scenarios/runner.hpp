#pragma once
// The end-to-end runner: builds the world from a scenario, steps it; each robot camera that sees
// a person renders a frame at its frame rate and its recognizer (DiG-Net on the rendered pixels)
// turns windows of frames into class scores; the windows of every robot that sees the same person
// are fused; the person's segmenter and matcher turn them into commands; the fleet driver plans
// and drives. Robots that see nobody neither render nor recognize.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/segmenter.hpp"
#include "digfleet/perception/stream_recognizer.hpp"
#include "digfleet/perception/video_source.hpp"
#include "digfleet/scenarios/fleet_driver.hpp"
#include "digfleet/scenarios/metrics.hpp"
#include "digfleet/scenarios/scenario.hpp"
#include "digfleet/sim2d/camera.hpp"

namespace digfleet::scenarios {

// One robot's recognizer: frames in, a window's scores when one is due. The shipped one reads
// only frame.image; the world is there for test doubles that stand in for the model.
class WindowRecognizer {
 public:
  WindowRecognizer() = default;
  WindowRecognizer(const WindowRecognizer&) = delete;
  WindowRecognizer& operator=(const WindowRecognizer&) = delete;
  virtual ~WindowRecognizer() = default;
  virtual std::optional<perception::WindowScores> push(const sim2d::CameraFrame& frame,
                                                       const sim2d::World& world) = 0;
};
using RecognizerFactory =
    std::function<Result<std::unique_ptr<WindowRecognizer>>(const std::string& robot)>;

// DiG-Net from the scenario's model file with the scenario's person detector (a range .yml or a
// cnn .pt model): both files are loaded once; each robot gets its own streaming front end.
Result<RecognizerFactory> make_dignet_recognizers(const Scenario& scenario);

// A webcam (or any video source) in place of one robot's rendered frames.
struct LiveInput {
  std::string robot;  // the robot whose camera it replaces
  std::unique_ptr<perception::VideoSource> source;
};
// Opens camera `index`; the error names the camera and says what to check.
Result<std::unique_ptr<perception::VideoSource>> open_live_camera(int index);

struct RunOptions {
  std::optional<std::uint64_t> seed;            // replaces the scenario's seed
  RecognizerFactory recognizers;                // empty: make_dignet_recognizers(scenario)
  std::optional<std::filesystem::path> replay;  // .mp4/.avi or a folder of PNG frames
  double replay_fps = 10.0;
  std::string replay_camera;  // robot whose camera is the inset ("" : the first that sees someone)
  std::optional<LiveInput> live;
  // false: camera frames carry the observations but no pixels. Only for recognizers that do not
  // read pixels (the tests' stand-in for the model); DiG-Net needs true (the default).
  bool render_pixels = true;
  // The fleet driver: unset, the scenario's `fleet` (default dds: the coordinator and robot
  // agents over DDS); each kind takes its own settings.
  std::optional<FleetKind> fleet_kind;
  DirectFleetConfig fleet;                          // for FleetKind::kDirect
  DdsFleetConfig dds_fleet;                         // for FleetKind::kDds
  std::function<void(double sim_time_s)> progress;  // called about once a simulated second
};

struct TimelineEntry {
  double time_s = 0.0;
  std::string kind;  // script | token | command | feedback | fleet
  std::string person;
  std::string robot;
  std::string text;
};

struct RecognizedToken {
  std::string person;
  int gesture = 12;
  double start_s = 0.0, end_s = 0.0;
  double confidence = 0.0;
  std::vector<std::string> robots;  // robots whose windows were fused into it
};

struct RunResult {
  RunSummary summary;  // scenario, seed, tokens, commands counts, collisions, success, ...
  std::vector<std::string> failed_checks;
  std::vector<RecognizedToken> tokens;
  std::vector<IssuedCommand> commands;
  std::vector<ExpectedCommand> expected_commands;
  std::vector<FinalRobot> robots;
  int goals_reached = 0;
  int windows = 0;          // recognition windows computed (all robots)
  int moving_windows = 0;   // of them, gated as recorded by a moving camera (moving_camera.hpp)
  int frames_rendered = 0;  // camera frames rendered (all robots)
  std::uint64_t world_hash = 0;
  std::vector<TimelineEntry> timeline;
};

Result<RunResult> run_scenario(const Scenario& scenario, RunOptions options = {});

// The JSON of `digfleet run` (DESIGN.md keys plus details). Wall-clock fields are left out when
// `include_wall_time` is false, so that the golden test compares whole documents.
std::string result_to_json(const RunResult& result, bool include_wall_time = true);
// Reads back the summary from that JSON (for `digfleet evaluate`).
Result<RunSummary> summary_from_json(const std::string& text, const std::string& source);
// The JSON of `digfleet evaluate`.
std::string evaluation_to_json(const Evaluation& evaluation, const std::vector<RunSummary>& runs);
// Its token breakdown alone, which `digfleet eval-stream` writes too: `by_distance`,
// `by_condition`, `confusion` and `token_errors` (insertions and deletions by class name).
std::string token_breakdown_json(const Evaluation& evaluation);

}  // namespace digfleet::scenarios
