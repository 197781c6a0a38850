// The robot agent's step: stop orders, assignments, the drive, statuses, state, heartbeat.

#include "digfleet/fleet/agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "messages.hpp"

namespace digfleet::fleet {

struct RobotAgent::Impl {
  AgentConfig config;
  std::unique_ptr<Drive> drive;
  msg::TypedReader<StopOrder> stops;
  msg::TypedReader<Assignment> assignments;
  msg::TypedWriter<RobotState> states;
  msg::TypedWriter<TaskStatus> statuses;
  msg::TypedWriter<Heartbeat> heartbeats;
  AgentStats stats;

  std::optional<Assignment> current;
  std::uint32_t assignment_seq = 0;
  TaskState task_state = TaskState::kIdle;
  double wait_until_s = 0.0;
  std::uint32_t state_seq = 0;
  std::uint32_t status_seq = 0;
  std::uint32_t heartbeat_seq = 0;
  std::optional<double> last_step_s;
  double next_state_s = 0.0;
  double next_heartbeat_s = 0.0;
  double battery = 1.0;
  Pose2D last_pose;
  double last_moved_s = 0.0;  // when the robot last made progress (blocked detection)

  Impl(AgentConfig c, std::unique_ptr<Drive> d, msg::TypedReader<StopOrder> so,
       msg::TypedReader<Assignment> as, msg::TypedWriter<RobotState> st,
       msg::TypedWriter<TaskStatus> ts, msg::TypedWriter<Heartbeat> hb)
      : config(std::move(c)),
        drive(std::move(d)),
        stops(std::move(so)),
        assignments(std::move(as)),
        states(std::move(st)),
        statuses(std::move(ts)),
        heartbeats(std::move(hb)),
        state_seq(config.initial_seq),
        status_seq(config.initial_seq),
        heartbeat_seq(config.initial_seq) {
    last_pose = drive->state().pose;
  }

  void report(TaskState state, const std::string& message, double now) {
    task_state = state;
    TaskStatus s;
    s.robot_id = config.robot_id;
    s.seq = ++status_seq;
    s.task_id = current ? current->task_id : "";
    s.assignment_seq = assignment_seq;
    s.state = state;
    s.progress = drive->state().progress;
    s.message = message;
    s.stamp_s = now;
    if (Status w = statuses.write(s); !w)
      spdlog::warn("agent {}: {}", config.robot_id, w.error().message);
  }

  void hold(const std::string& why, double now) {
    drive->stop();
    if (current && !is_terminal(task_state)) report(TaskState::kStopped, why, now);
  }

  void read_stops(double now) {
    (void)stops.take([&](const StopOrder& s, const SampleInfo& info) {
      if (!info.valid_data) return;
      if (s.robot_id != config.robot_id && s.robot_id != "*") return;
      ++stats.stops;
      hold(s.reason.empty() ? "stop" : s.reason, now);
    });
  }

  void read_assignments(double now) {
    std::optional<Assignment> newest;
    (void)assignments.take([&](const Assignment& a, const SampleInfo& info) {
      if (!info.valid_data || a.robot_id != config.robot_id) return;
      if (a.seq <= assignment_seq) {
        if (a.seq < assignment_seq) {
          ++stats.rejected_messages;
          spdlog::warn("agent {}: stale assignment seq {} < {}", config.robot_id, a.seq,
                       assignment_seq);
        }
        return;
      }
      if (Status v = validate(a); !v) {
        ++stats.rejected_messages;
        spdlog::warn("agent {}: {}", config.robot_id, v.error().message);
        return;
      }
      if (!newest || a.seq > newest->seq) newest = a;
    });
    if (!newest) return;
    if (current && !is_terminal(task_state) && current->task_id != newest->task_id) {
      report(TaskState::kStopped, "superseded by " + newest->task_id, now);
    }
    assignment_seq = newest->seq;
    ++stats.assignments;
    if (newest->action == "stop" || newest->action == "cancel") {
      drive->stop();
      current = newest;
      task_state = TaskState::kStopped;
      return;
    }
    current = newest;
    report(TaskState::kAcknowledged, "", now);
    last_moved_s = now;
    if (current->start_delay_s > 0.0) {
      drive->set_path(TimedPath{});
      wait_until_s = now + current->start_delay_s;
      report(TaskState::kWaiting, "waiting " + std::to_string(current->start_delay_s) + " s", now);
    } else {
      start(now);
    }
  }

  void start(double now) {
    drive->set_path(current->path);
    last_moved_s = now;
    report(TaskState::kExecuting, "", now);
  }

  void watch(double now) {
    if (!current) return;
    if (task_state == TaskState::kWaiting && now >= wait_until_s) start(now);
    if (task_state != TaskState::kExecuting) return;
    const DriveState d = drive->state();
    switch (d.status) {
      case DriveState::Status::kReached:
        report(TaskState::kDone, "goal reached", now);
        return;
      case DriveState::Status::kFailed:
        report(TaskState::kFailed, "drive failed", now);
        return;
      case DriveState::Status::kBlocked:
        report(TaskState::kBlocked, "drive blocked", now);
        return;
      default:
        break;
    }
    const double moved = std::hypot(d.pose.x - last_pose.x, d.pose.y - last_pose.y) +
                         std::abs(std::remainder(d.pose.yaw - last_pose.yaw, 2.0 * M_PI));
    if (moved > 1e-3) last_moved_s = now;
    if (now - last_moved_s > config.blocked_after_s) {
      report(TaskState::kBlocked,
             "no progress for " + std::to_string(config.blocked_after_s) + " s", now);
    }
  }

  RobotState snapshot(double now) const {
    const DriveState d = drive->state();
    RobotState s;
    s.robot_id = config.robot_id;
    s.seq = state_seq;
    s.stamp_s = now;
    s.pose = d.pose;
    s.speed = d.speed;
    s.turn_rate = d.turn_rate;
    s.battery = battery;
    s.task_id = current ? current->task_id : "";
    s.assignment_seq = assignment_seq;
    s.task_state = task_state;
    s.footprint_radius = drive->footprint_radius();
    s.max_speed = drive->max_speed();
    if (current) {
      s.goal = current->goal;
      s.action = current->action;
    }
    return s;
  }

  void step(double now) {
    const double dt = last_step_s ? std::max(0.0, now - *last_step_s) : 0.0;
    last_step_s = now;
    read_stops(now);
    read_assignments(now);
    drive->update(dt);
    const Pose2D pose = drive->state().pose;
    battery = std::max(0.0, battery - config.battery_drain_per_m *
                                          std::hypot(pose.x - last_pose.x, pose.y - last_pose.y));
    watch(now);
    last_pose = pose;
    if (now >= next_state_s) {
      ++state_seq;
      if (Status w = states.write(snapshot(now)); !w)
        spdlog::warn("agent {}: {}", config.robot_id, w.error().message);
      ++stats.states;
      next_state_s = now + config.state_period_s;
    }
    if (now >= next_heartbeat_s) {
      (void)heartbeats.write(Heartbeat{config.robot_id, ++heartbeat_seq, now});
      next_heartbeat_s = now + config.heartbeat_period_s;
    }
  }
};

Result<std::unique_ptr<RobotAgent>> RobotAgent::create(Participant& participant,
                                                       std::unique_ptr<Drive> drive,
                                                       const AgentConfig& config) {
  if (config.robot_id.empty() || config.robot_id == "*") {
    return Error{"robot agent: --id must be a non-empty name other than '*'"};
  }
  if (!drive) return Error{"robot agent '" + config.robot_id + "': no drive"};
  if (!(config.state_period_s > 0.0 && config.state_period_s <= 0.1)) {
    return Error{"robot agent '" + config.robot_id +
                 "': state_period_s must be in (0, 0.1] (>= 10 Hz)"};
  }
  auto stops = msg::TypedReader<StopOrder>::create(participant);
  if (!stops) return stops.error();
  // Depth 8 on the reader: an older (forged or late) sample must not displace a newer one
  // before the agent has compared their sequence numbers.
  QosSpec assignment_qos = topics::assignment_qos();
  assignment_qos.history_depth = 8;
  auto assignments = msg::TypedReader<Assignment>::create(participant, assignment_qos);
  if (!assignments) return assignments.error();
  auto states = msg::TypedWriter<RobotState>::create(participant);
  if (!states) return states.error();
  auto statuses = msg::TypedWriter<TaskStatus>::create(participant);
  if (!statuses) return statuses.error();
  auto heartbeats = msg::TypedWriter<Heartbeat>::create(
      participant, topics::heartbeat_qos(config.liveliness_lease_s));
  if (!heartbeats) return heartbeats.error();
  auto impl = std::make_unique<Impl>(config, std::move(drive), std::move(stops.value()),
                                     std::move(assignments.value()), std::move(states.value()),
                                     std::move(statuses.value()), std::move(heartbeats.value()));
  return std::unique_ptr<RobotAgent>(new RobotAgent(std::move(impl)));
}

RobotAgent::RobotAgent(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotAgent::~RobotAgent() = default;
void RobotAgent::step(double now_s) {
  impl_->step(now_s);
}
RobotState RobotAgent::state() const {
  return impl_->snapshot(impl_->last_step_s.value_or(0.0));
}
const std::string& RobotAgent::id() const {
  return impl_->config.robot_id;
}
Drive& RobotAgent::drive() {
  return *impl_->drive;
}
AgentStats RobotAgent::stats() const {
  return impl_->stats;
}

}  // namespace digfleet::fleet
