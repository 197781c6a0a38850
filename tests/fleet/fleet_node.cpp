// Test helper: `fleet_node coordinator ...` / `fleet_node robot --id ID ...`, the same loops as
// `digfleet coordinator` / `digfleet robot` without linking the whole app.

#include <CLI/CLI.hpp>
#include <csignal>

#include "digfleet/fleet_sim/node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  CLI::App app{"fleet_node"};
  app.require_subcommand(1);
  digfleet::fleet::CoordinatorNodeOptions c;
  digfleet::fleet::RobotNodeOptions r;
  std::string pose = "0,0,0";
  std::string security_c, security_r, identity_c = "coordinator", identity_r = "robot";
  CLI::App* coord = app.add_subcommand("coordinator");
  coord->add_option("--domain", c.dds.domain);
  coord->add_option("--partition", c.dds.partition);
  coord->add_option("--duration", c.duration_s);
  coord->add_option("--json", c.json_out);
  coord->add_option("--map", c.map_file);
  coord->add_option("--security", security_c);
  CLI::App* robot = app.add_subcommand("robot");
  robot->add_option("--domain", r.dds.domain);
  robot->add_option("--partition", r.dds.partition);
  robot->add_option("--duration", r.duration_s);
  robot->add_option("--id", r.id)->required();
  robot->add_option("--pose", pose);
  robot->add_option("--map", r.map_file);
  robot->add_option("--security", security_r);
  CLI11_PARSE(app, argc, argv);
  if (coord->parsed()) {
    c.dds.security.dir = security_c;
    c.dds.security.identity = identity_c;
    return digfleet::fleet::run_coordinator_node(c, &g_stop);
  }
  auto p = digfleet::fleet::parse_pose(pose, "--pose");
  if (!p) return 2;
  r.pose = p.value();
  r.dds.security.dir = security_r;
  r.dds.security.identity = identity_r;
  return digfleet::fleet::run_robot_node(r, &g_stop);
}
