// `digfleet coordinator`: the fleet coordinator as its own process over DDS (fleet/README.md).

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "digfleet/fleet_sim/node.hpp"
#include "fleet_options.hpp"

namespace digfleet::app {
namespace {

std::atomic<bool> g_coordinator_stop{false};
void stop_coordinator(int) {
  g_coordinator_stop = true;
}

}  // namespace

Action add_coordinator_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("coordinator", "run the fleet coordinator over DDS");
  auto options = std::make_shared<fleet::CoordinatorNodeOptions>();
  auto robots = std::make_shared<std::string>();
  auto security = std::make_shared<std::string>();
  add_fleet_options(cmd, options->map_file, options->dds, *security, options->duration_s);
  cmd->add_option("--robots", *robots,
                  "expected robots: a count N (r1..rN) or comma-separated names");
  cmd->add_option("--json", options->json_out, "write a summary (robots, tasks, events) here");
  return [options, robots, security]() {
    if (!robots->empty()) {
      if (robots->find_first_not_of("0123456789") == std::string::npos) {
        for (int i = 1; i <= std::stoi(*robots); ++i)
          options->robots.push_back("r" + std::to_string(i));
      } else {
        std::stringstream in(*robots);
        for (std::string name; std::getline(in, name, ',');) {
          if (!name.empty()) options->robots.push_back(name);
        }
      }
    }
    if (!security->empty()) {
      options->dds.security.dir = *security;
      options->dds.security.identity = "coordinator";
    }
    std::signal(SIGINT, stop_coordinator);
    std::signal(SIGTERM, stop_coordinator);
    return fleet::run_coordinator_node(*options, &g_coordinator_stop);
  };
}

}  // namespace digfleet::app
