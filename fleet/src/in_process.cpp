// One participant, one coordinator, N agents, one simulated clock.

#include "digfleet/fleet/in_process.hpp"

#include <unistd.h>

#include <atomic>
#include <map>

#include "messages.hpp"

namespace digfleet::fleet {

struct InProcessFleet::Impl {
  InProcessFleetConfig config;
  Participant participant;
  std::unique_ptr<Coordinator> coordinator;
  msg::TypedWriter<FleetCommand> commands;
  std::map<std::string, std::unique_ptr<RobotAgent>> agents;
  double now = 0.0;
  std::uint32_t command_seq = 0;

  Impl(InProcessFleetConfig c, Participant p, std::unique_ptr<Coordinator> co,
       msg::TypedWriter<FleetCommand> w)
      : config(std::move(c)),
        participant(std::move(p)),
        coordinator(std::move(co)),
        commands(std::move(w)) {}
};

Result<std::unique_ptr<InProcessFleet>> InProcessFleet::create(const MapDescription& map,
                                                               const InProcessFleetConfig& config) {
  static std::atomic<int> counter{0};
  InProcessFleetConfig cfg = config;
  cfg.dds.peers.clear();
  cfg.dds.multicast = false;
  cfg.dds.partition =
      "digfleet-inproc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  Result<planner::MapGeometry> geometry = planner::MapGeometry::build(map, cfg.geometry);
  if (!geometry) return geometry.error();
  auto shared = std::make_shared<const planner::MapGeometry>(std::move(geometry.value()));
  Result<Participant> participant = Participant::create(cfg.dds);
  if (!participant) return participant.error();
  Result<std::unique_ptr<Coordinator>> coordinator =
      Coordinator::create(participant.value(), shared, cfg.coordinator);
  if (!coordinator) return coordinator.error();
  auto writer = msg::TypedWriter<FleetCommand>::create(participant.value());
  if (!writer) return writer.error();
  // The coordinator holds references into the participant's entities only by handle: moving the
  // Participant object keeps every handle valid.
  auto impl = std::make_unique<Impl>(cfg, std::move(participant.value()),
                                     std::move(coordinator.value()), std::move(writer.value()));
  return std::unique_ptr<InProcessFleet>(new InProcessFleet(std::move(impl)));
}

InProcessFleet::InProcessFleet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

InProcessFleet::~InProcessFleet() {
  // Agents and the coordinator delete their readers and writers before the participant goes.
  impl_->agents.clear();
  impl_->coordinator.reset();
}

Status InProcessFleet::add_robot(const std::string& robot_id, std::unique_ptr<Drive> drive) {
  if (impl_->agents.count(robot_id)) return Error{"robot '" + robot_id + "' already in the fleet"};
  AgentConfig agent = impl_->config.agent;
  agent.robot_id = robot_id;
  Result<std::unique_ptr<RobotAgent>> created =
      RobotAgent::create(impl_->participant, std::move(drive), agent);
  if (!created) return created.error();
  impl_->agents.emplace(robot_id, std::move(created.value()));
  return Status::success();
}

Status InProcessFleet::add_robot(const std::string& robot_id, const Pose2D& start) {
  KinematicDriveConfig drive;
  drive.footprint_radius = impl_->config.coordinator.planner.footprint_radius;
  drive.max_speed = impl_->config.coordinator.planner.timing.max_speed;
  return add_robot(robot_id, std::make_unique<KinematicDrive>(start, drive));
}

Status InProcessFleet::remove_robot(const std::string& robot_id) {
  if (impl_->agents.erase(robot_id) == 0) return Error{"robot '" + robot_id + "' not in the fleet"};
  return Status::success();
}

Status InProcessFleet::submit(const FleetCommand& command) {
  FleetCommand c = command;
  if (c.seq == 0) c.seq = ++impl_->command_seq;
  return impl_->commands.write(c);
}

void InProcessFleet::step(double dt_s) {
  impl_->now += std::max(0.0, dt_s);
  for (auto& [id, agent] : impl_->agents) agent->step(impl_->now);
  impl_->coordinator->step(impl_->now);
}

bool InProcessFleet::run_until_idle(double timeout_s, double dt_s) {
  const double end = impl_->now + timeout_s;
  while (impl_->now < end) {
    step(dt_s);
    const std::vector<TaskView> tasks = impl_->coordinator->tasks();
    bool idle = true;
    for (const TaskView& t : tasks) idle = idle && is_terminal(t.state);
    if (idle) return true;
  }
  return false;
}

double InProcessFleet::time_s() const {
  return impl_->now;
}

std::vector<std::string> InProcessFleet::robot_ids() const {
  std::vector<std::string> ids;
  for (const auto& [id, agent] : impl_->agents) ids.push_back(id);
  return ids;
}

std::optional<RobotState> InProcessFleet::robot_state(const std::string& robot_id) const {
  auto it = impl_->agents.find(robot_id);
  if (it == impl_->agents.end()) return std::nullopt;
  return it->second->state();
}

std::vector<RobotState> InProcessFleet::robot_states() const {
  std::vector<RobotState> out;
  for (const auto& [id, agent] : impl_->agents) out.push_back(agent->state());
  return out;
}

const std::vector<FleetEvent>& InProcessFleet::events() const {
  return impl_->coordinator->events();
}
std::vector<TaskView> InProcessFleet::tasks() const {
  return impl_->coordinator->tasks();
}
Coordinator& InProcessFleet::coordinator() {
  return *impl_->coordinator;
}

RobotAgent* InProcessFleet::agent(const std::string& robot_id) {
  auto it = impl_->agents.find(robot_id);
  return it == impl_->agents.end() ? nullptr : it->second.get();
}

Participant& InProcessFleet::participant() {
  return impl_->participant;
}

}  // namespace digfleet::fleet
