#pragma once
// The DDS options `digfleet coordinator` and `digfleet robot` share.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "digfleet/fleet/dds.hpp"

namespace digfleet::app {

// --map, --domain, --interface, --peers, --partition, --security, --duration.
inline void add_fleet_options(CLI::App* cmd, std::filesystem::path& map, fleet::DdsConfig& dds,
                              std::string& security, double& duration_s) {
  cmd->add_option("--map", map, "sim2d YAML map (default: a 30 x 30 m open hall)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--domain", dds.domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd->add_option("--interface", dds.interface, "network interface address or name");
  cmd->add_option("--peers", dds.peers, "unicast discovery peers (addresses)");
  cmd->add_option("--partition", dds.partition, "DDS partition of this fleet");
  cmd->add_option("--security", security,
                  "DDS Security directory (fleet/security/make-test-pki.sh)");
  cmd->add_option("--duration", duration_s, "seconds to run (default: until SIGINT)");
}

}  // namespace digfleet::app
