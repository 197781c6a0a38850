// digfleet run: one end-to-end scenario (sim2d world, robot cameras, DiG-Net, interpreter, fleet).

#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "digfleet/scenarios/runner.hpp"

namespace digfleet::app {
namespace {

struct RunArguments {
  std::string scenario;
  std::string json_out;
  std::string replay;
  std::string model;
  std::string replay_camera;
  int camera = -1;
  std::string live_robot;
  long long seed = -1;
  bool quiet = false;
};

int run_run(const RunArguments& a) {
  scenarios::LoadOptions load;
  if (!a.model.empty()) load.model = a.model;
  Result<scenarios::Scenario> scenario = scenarios::load_scenario(a.scenario, load);
  if (!scenario) {
    std::cerr << "digfleet run: " << scenario.error().message << '\n';
    return 1;
  }
  scenarios::RunOptions options;
  if (a.seed >= 0) options.seed = static_cast<std::uint64_t>(a.seed);
  if (!a.replay.empty()) options.replay = a.replay;
  options.replay_camera = a.replay_camera;
  if (a.camera >= 0) {
    Result<std::unique_ptr<perception::VideoSource>> source = scenarios::open_live_camera(a.camera);
    if (!source) {
      std::cerr << "digfleet run: " << source.error().message << '\n';
      return 1;
    }
    std::string robot = a.live_robot;
    if (robot.empty()) {
      for (const auto& r : scenario->robots) {
        if (r.has_camera && robot.empty()) robot = r.name;
      }
    }
    options.live = scenarios::LiveInput{robot, std::move(source.value())};
  }
  if (!a.quiet) {
    options.progress = [&](double t) {
      std::cerr << "\rdigfleet run: " << scenario->name << ": t = " << static_cast<int>(t) << " s"
                << std::flush;
    };
  }
  Result<scenarios::RunResult> result = scenarios::run_scenario(*scenario, std::move(options));
  if (!a.quiet) std::cerr << '\n';
  if (!result) {
    std::cerr << "digfleet run: " << result.error().message << '\n';
    return 1;
  }
  const std::string json = scenarios::result_to_json(*result);
  if (!a.json_out.empty()) {
    std::ofstream out(a.json_out);
    if (!(out << json << '\n')) {
      std::cerr << "digfleet run: --json: cannot write " << a.json_out << '\n';
      return 1;
    }
  }
  if (!a.quiet) {
    std::cout << scenario->name << ": " << (result->summary.success ? "success" : "FAILED") << " ("
              << result->commands.size() << " commands, " << result->summary.sim_time_s
              << " s simulated, " << result->summary.wall_time_s << " s wall)\n";
    for (const auto& f : result->failed_checks) std::cout << "  " << f << '\n';
  }
  return 0;
}

}  // namespace

Action add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArguments>();
  CLI::App* cmd = app.add_subcommand("run", "Run one end-to-end scenario");
  cmd->add_option("scenario", args->scenario, "Scenario YAML file")->required();
  cmd->add_option("--json", args->json_out, "Write the result JSON here");
  cmd->add_option("--replay", args->replay, "Write the top-down replay (.mp4, .avi or a folder)");
  cmd->add_option("--replay-camera", args->replay_camera, "Robot whose camera is the inset");
  cmd->add_option("--model", args->model, "Replace the scenario's model file");
  cmd->add_option("--seed", args->seed, "Replace the scenario's seed");
  cmd->add_option("--camera", args->camera, "Feed webcam N to a robot instead of rendered frames");
  cmd->add_option("--robot", args->live_robot,
                  "The robot the --camera replaces (default: the first with a camera)");
  cmd->add_flag("--quiet", args->quiet, "No progress or summary");
  return [args] { return run_run(*args); };
}

}  // namespace digfleet::app
