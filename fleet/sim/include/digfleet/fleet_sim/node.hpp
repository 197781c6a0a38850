#pragma once
// The fleet as separate processes: the loops behind `digfleet coordinator` and
// `digfleet robot --id ID` (app/) and the test helper tests/fleet/fleet_node. Each loop runs on
// the wall clock (steady_clock), waits on a DDS waitset between rounds and returns an exit code.

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/fleet/coordinator.hpp"
#include "digfleet/fleet/dds.hpp"

namespace digfleet::fleet {

// The map of a node: a sim2d YAML map file, or planner::open_hall_map() when `path` is empty.
Result<MapDescription> load_node_map(const std::filesystem::path& path);

struct CoordinatorNodeOptions {
  DdsConfig dds;
  std::filesystem::path map_file;   // sim2d YAML; empty: the 30 x 30 m open hall
  std::vector<std::string> robots;  // expected robot ids (reported when missing); may be empty
  double duration_s = 0.0;          // s, run this long; 0: until *stop is set
  double rate_hz = 50.0;            // coordinator rounds per second (at most)
  std::filesystem::path json_out;   // summary: robots, tasks, events, stats
  CoordinatorConfig coordinator;
};

struct RobotNodeOptions {
  DdsConfig dds;
  std::filesystem::path map_file;
  std::string id;
  Pose2D pose;              // m, m, rad: the start pose in the robot's own sim2d world
  double duration_s = 0.0;  // s; 0: until *stop is set
  double rate_hz = 50.0;    // control and physics rounds per second
  double state_rate_hz = 20.0;
};

// Return 0 on a clean end, 1 on a setup error (printed to stderr).
int run_coordinator_node(const CoordinatorNodeOptions& options, const std::atomic<bool>* stop);
int run_robot_node(const RobotNodeOptions& options, const std::atomic<bool>* stop);

// "x,y" or "x,y,yaw" (m, m, rad). Error names the flag.
Result<Pose2D> parse_pose(const std::string& text, const std::string& flag);

}  // namespace digfleet::fleet
