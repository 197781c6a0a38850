// `digfleet robot --id ID`: one robot agent driving a sim2d robot, as its own process over DDS.

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "digfleet/fleet_sim/node.hpp"
#include "fleet_options.hpp"

namespace digfleet::app {
namespace {

std::atomic<bool> g_robot_stop{false};
void stop_robot(int) {
  g_robot_stop = true;
}

}  // namespace

Action add_robot_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("robot", "run one robot agent (sim2d drive) over DDS");
  auto options = std::make_shared<fleet::RobotNodeOptions>();
  auto pose = std::make_shared<std::string>("0,0,0");
  auto security = std::make_shared<std::string>();
  add_fleet_options(cmd, options->map_file, options->dds, *security, options->duration_s);
  cmd->add_option("--id", options->id, "robot name, unique in the fleet")->required();
  cmd->add_option("--pose", *pose, "start pose x,y[,yaw] (m, m, rad)");
  return [options, pose, security]() {
    Result<Pose2D> parsed = fleet::parse_pose(*pose, "--pose");
    if (!parsed) {
      std::cerr << "digfleet robot: " << parsed.error().message << "\n";
      return 2;
    }
    options->pose = parsed.value();
    if (!security->empty()) {
      options->dds.security.dir = *security;
      options->dds.security.identity = "robot";
    }
    std::signal(SIGINT, stop_robot);
    std::signal(SIGTERM, stop_robot);
    return fleet::run_robot_node(*options, &g_robot_stop);
  };
}

}  // namespace digfleet::app
