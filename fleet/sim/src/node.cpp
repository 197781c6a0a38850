#include "digfleet/fleet_sim/node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "digfleet/fleet/agent.hpp"
#include "digfleet/fleet_sim/sim_drive.hpp"
#include "digfleet/planner/sample_maps.hpp"
#include "digfleet/sim2d/map_io.hpp"

namespace digfleet::fleet {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool should_stop(const std::atomic<bool>* stop, double elapsed, double duration) {
  return (stop && stop->load()) || (duration > 0.0 && elapsed >= duration);
}

}  // namespace

Result<MapDescription> load_node_map(const std::filesystem::path& path) {
  if (path.empty()) return planner::open_hall_map();
  return sim2d::load_map(path);
}

Result<Pose2D> parse_pose(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return Error{flag + " '" + text + "': '" + item + "' is not a number"};
    }
  }
  if (v.size() != 2 && v.size() != 3)
    return Error{flag + " '" + text + "': expected x,y or x,y,yaw"};
  for (double x : v) {
    if (!std::isfinite(x)) return Error{flag + " '" + text + "': not finite"};
  }
  return Pose2D{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

int run_coordinator_node(const CoordinatorNodeOptions& options, const std::atomic<bool>* stop) {
  Result<MapDescription> map = load_node_map(options.map_file);
  if (!map) {
    std::cerr << "digfleet coordinator: --map: " << map.error().message << "\n";
    return 1;
  }
  Result<planner::MapGeometry> geometry = planner::MapGeometry::build(map.value());
  if (!geometry) {
    std::cerr << "digfleet coordinator: --map: " << geometry.error().message << "\n";
    return 1;
  }
  Result<Participant> participant = Participant::create(options.dds);
  if (!participant) {
    std::cerr << "digfleet coordinator: " << participant.error().message << "\n";
    return 1;
  }
  CoordinatorConfig config = options.coordinator;
  if (config.task_prefix == "t") {
    // Unique across restarts: a restarted coordinator must not reuse its predecessor's task ids.
    config.task_prefix =
        "t" +
        std::to_string(std::chrono::system_clock::now().time_since_epoch().count() % 1000000000) +
        "-";
  }
  auto coordinator = Coordinator::create(
      participant.value(),
      std::make_shared<const planner::MapGeometry>(std::move(geometry.value())), config);
  if (!coordinator) {
    std::cerr << "digfleet coordinator: " << coordinator.error().message << "\n";
    return 1;
  }
  spdlog::info("coordinator: domain {}, interface {}, partition {}", options.dds.domain,
               options.dds.interface, options.dds.partition);
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / options.rate_hz);
  size_t events_seen = 0;
  while (!should_stop(stop, seconds_since(start), options.duration_s)) {
    const auto round = std::chrono::steady_clock::now();
    coordinator.value()->step(seconds_since(start));
    const auto& events = coordinator.value()->events();
    for (; events_seen < events.size(); ++events_seen) {
      const FleetEvent& e = events[events_seen];
      spdlog::info("coordinator: {:.3f} {} {} {} {}", e.time_s, event_kind_name(e.kind), e.robot_id,
                   e.task_id, e.message);
    }
    std::this_thread::sleep_until(
        round + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period));
  }
  if (!options.json_out.empty()) {
    nlohmann::json j;
    const CoordinatorStats stats = coordinator.value()->stats();
    j["stats"] = {{"commands", stats.commands},
                  {"assignments", stats.assignments},
                  {"states", stats.states},
                  {"rejected_messages", stats.rejected_messages}};
    j["robots"] = nlohmann::json::array();
    for (const RobotView& r : coordinator.value()->robots()) {
      j["robots"].push_back({{"id", r.state.robot_id},
                             {"alive", r.alive},
                             {"pose", {r.state.pose.x, r.state.pose.y, r.state.pose.yaw}},
                             {"task", r.state.task_id},
                             {"task_state", task_state_name(r.state.task_state)}});
    }
    std::vector<std::string> missing;
    for (const std::string& id : options.robots) {
      if (!coordinator.value()->robot(id)) missing.push_back(id);
    }
    j["missing_robots"] = missing;
    j["tasks"] = nlohmann::json::array();
    for (const TaskView& t : coordinator.value()->tasks()) {
      j["tasks"].push_back({{"id", t.task_id},
                            {"robot", t.robot_id},
                            {"action", t.action},
                            {"state", task_state_name(t.state)},
                            {"reassignments", t.reassignments}});
    }
    j["events"] = nlohmann::json::array();
    for (const FleetEvent& e : coordinator.value()->events()) {
      j["events"].push_back({{"t", e.time_s},
                             {"kind", event_kind_name(e.kind)},
                             {"robot", e.robot_id},
                             {"task", e.task_id},
                             {"message", e.message}});
    }
    std::ofstream out(options.json_out);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "digfleet coordinator: --json " << options.json_out << ": cannot write\n";
      return 1;
    }
  }
  return 0;
}

int run_robot_node(const RobotNodeOptions& options, const std::atomic<bool>* stop) {
  Result<MapDescription> map = load_node_map(options.map_file);
  if (!map) {
    std::cerr << "digfleet robot: --map: " << map.error().message << "\n";
    return 1;
  }
  Result<sim2d::World> world = sim2d::World::create(map.value());
  if (!world) {
    std::cerr << "digfleet robot: --map: " << world.error().message << "\n";
    return 1;
  }
  Result<sim2d::RobotId> robot = world.value().add_robot(options.id, options.pose);
  if (!robot) {
    std::cerr << "digfleet robot: --pose: " << robot.error().message << "\n";
    return 1;
  }
  auto drive = SimDrive::create(world.value(), robot.value());
  if (!drive) {
    std::cerr << "digfleet robot: " << drive.error().message << "\n";
    return 1;
  }
  Result<Participant> participant = Participant::create(options.dds);
  if (!participant) {
    std::cerr << "digfleet robot: " << participant.error().message << "\n";
    return 1;
  }
  AgentConfig config;
  config.robot_id = options.id;
  config.state_period_s = 1.0 / options.state_rate_hz;
  // Above any sequence number a predecessor of this process used (milliseconds of wall clock).
  config.initial_seq =
      static_cast<std::uint32_t>((std::chrono::duration_cast<std::chrono::milliseconds>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count() /
                                  10) &
                                 0x7fffffff);
  auto agent = RobotAgent::create(participant.value(), std::move(drive.value()), config);
  if (!agent) {
    std::cerr << "digfleet robot: " << agent.error().message << "\n";
    return 1;
  }
  spdlog::info("robot {}: at {:.2f},{:.2f}, domain {}", options.id, options.pose.x, options.pose.y,
               options.dds.domain);
  const auto start = std::chrono::steady_clock::now();
  const double dt = 1.0 / options.rate_hz;
  double sim_t = 0.0;
  while (!should_stop(stop, seconds_since(start), options.duration_s)) {
    const double now = seconds_since(start);
    agent.value()->step(now);
    // Physics catches up with the wall clock in whole fixed steps.
    while (sim_t + world.value().config().time_step_s <= now) {
      world.value().step();
      sim_t += world.value().config().time_step_s;
    }
    std::this_thread::sleep_until(start +
                                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(now + dt)));
  }
  return 0;
}

}  // namespace digfleet::fleet
