// `digfleet robot --id ID`: one robot agent driving a sim2d robot, as its own process over DDS.

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "digfleet/fleet_sim/node.hpp"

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
  cmd->add_option("--id", options->id, "robot name, unique in the fleet")->required();
  cmd->add_option("--pose", *pose, "start pose x,y[,yaw] (m, m, rad)");
  cmd->add_option("--map", options->map_file, "sim2d YAML map (default: a 30 x 30 m open hall)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--domain", options->dds.domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd->add_option("--interface", options->dds.interface, "network interface address or name");
  cmd->add_option("--peers", options->dds.peers, "unicast discovery peers (addresses)");
  cmd->add_option("--partition", options->dds.partition, "DDS partition of this fleet");
  cmd->add_option("--security", *security,
                  "DDS Security directory (fleet/security/make-test-pki.sh)");
  cmd->add_option("--duration", options->duration_s, "seconds to run (default: until SIGINT)");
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
