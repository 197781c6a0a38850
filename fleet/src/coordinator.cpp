// The coordinator's step: stops, liveliness, statuses, states, commands, timeouts, pending work.

#include "digfleet/fleet/coordinator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "digfleet/planner/timing.hpp"
#include "messages.hpp"

namespace digfleet::fleet {
namespace {

bool is_stop(const std::string& action) {
  return action == "stop";
}
bool is_cancel(const std::string& action) {
  return action == "cancel";
}

const interpreter::Parameter* find_param(const interpreter::Command& c, const std::string& name) {
  for (const interpreter::Parameter& p : c.parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

double number_param(const interpreter::Command& c, const std::string& name) {
  const interpreter::Parameter* p = find_param(c, name);
  if (!p || !p->value.is_number) return 0.0;
  if (p->value.unit == "deg") return p->value.number * std::numbers::pi / 180.0;
  return p->value.number;
}

}  // namespace

struct Coordinator::Impl {
  struct Robot {
    RobotState state;
    bool have_state = false;
    bool alive = false;
    double last_heard_s = 0.0;
    std::uint32_t last_state_seq = 0;
    std::uint32_t last_status_seq = 0;
    std::uint32_t next_assignment_seq = 1;
  };
  struct Task {
    TaskView view;
    FleetCommand command;
    std::uint32_t assignment_seq = 0;
    double assigned_s = 0.0;
    double duration_s = 0.0;      // of the path, wait included
    bool stick_to_robot = false;  // named/pointed/all: not re-bid, but reassigned when lost
    bool fixed_goal = false;      // adopted from a robot's state: the goal is absolute
  };

  CoordinatorConfig config;
  std::shared_ptr<const planner::MapGeometry> map;
  std::optional<planner::PathPlanner> path_planner;
  planner::TrafficSchedule schedule;
  msg::TypedReader<FleetCommand> commands;
  msg::TypedReader<RobotState> states;
  msg::TypedReader<TaskStatus> statuses;
  msg::TypedReader<Heartbeat> heartbeats;
  msg::TypedWriter<Assignment> assignments;
  msg::TypedWriter<StopOrder> stops;
  msg::TypedWriter<FleetEvent> feedback;
  std::map<std::string, Robot> robots;
  std::vector<Task> tasks;  // in creation order
  std::map<std::string, std::uint32_t> last_command_seq;
  std::vector<FleetEvent> events;
  CoordinatorStats stats;
  std::uint32_t stop_seq = 0;
  std::uint64_t task_counter = 0;
  double now = 0.0;

  Impl(CoordinatorConfig c, std::shared_ptr<const planner::MapGeometry> m, planner::PathPlanner p,
       msg::TypedReader<FleetCommand> cmd, msg::TypedReader<RobotState> st,
       msg::TypedReader<TaskStatus> ts, msg::TypedReader<Heartbeat> hb,
       msg::TypedWriter<Assignment> as, msg::TypedWriter<StopOrder> so,
       msg::TypedWriter<FleetEvent> fb)
      : config(std::move(c)),
        map(std::move(m)),
        path_planner(std::move(p)),
        schedule(config.schedule),
        commands(std::move(cmd)),
        states(std::move(st)),
        statuses(std::move(ts)),
        heartbeats(std::move(hb)),
        assignments(std::move(as)),
        stops(std::move(so)),
        feedback(std::move(fb)) {}

  void emit(FleetEvent::Kind kind, const std::string& robot, const std::string& task,
            const std::string& message) {
    FleetEvent e{kind, now, robot, task, message};
    if (kind == FleetEvent::Kind::kMessageRejected || kind == FleetEvent::Kind::kCommandRejected ||
        kind == FleetEvent::Kind::kFailed || kind == FleetEvent::Kind::kRobotLost) {
      spdlog::warn("coordinator: {} {} {}: {}", event_kind_name(kind), robot, task, message);
    } else {
      spdlog::debug("coordinator: {} {} {}: {}", event_kind_name(kind), robot, task, message);
    }
    (void)feedback.write(e);
    events.push_back(std::move(e));
  }

  void reject_message(const std::string& robot, const std::string& why) {
    ++stats.rejected_messages;
    emit(FleetEvent::Kind::kMessageRejected, robot, "", why);
  }

  Task* find_task(const std::string& id) {
    for (Task& t : tasks) {
      if (t.view.task_id == id) return &t;
    }
    return nullptr;
  }

  Task* active_task_of(const std::string& robot) {
    for (Task& t : tasks) {
      if (t.view.robot_id == robot && !is_terminal(t.view.state)) return &t;
    }
    return nullptr;
  }

  std::vector<Candidate> candidates() {
    std::vector<Candidate> out;
    for (auto& [id, r] : robots) {
      if (!r.have_state) continue;
      Candidate c{id, r.state.pose, r.state.max_speed, r.alive, false, 0.0};
      if (Task* t = active_task_of(id)) {
        c.busy = true;
        c.remaining_s = std::max(0.0, t->duration_s - (now - t->assigned_s));
      }
      out.push_back(c);
    }
    return out;
  }

  Robot& touch(const std::string& id) {
    auto [it, inserted] = robots.try_emplace(id);
    Robot& r = it->second;
    if (!r.alive) {
      r.alive = true;
      r.last_state_seq = 0;
      r.last_status_seq = 0;
      emit(FleetEvent::Kind::kRobotJoined, id, "", inserted ? "joined" : "rejoined");
    }
    r.last_heard_s = now;
    return r;
  }

  // --- stop and cancel ---------------------------------------------------------------------

  std::vector<std::string> addressed(const FleetCommand& c, std::string* why) {
    std::vector<std::string> out;
    const interpreter::Target& target = c.command.target;
    switch (target.kind) {
      case interpreter::TargetKind::kNamed: {
        auto it = robots.find(target.name);
        if (it == robots.end() || !it->second.have_state || !it->second.alive) {
          *why = "unknown or lost robot '" + target.name + "'";
        } else {
          out.push_back(target.name);
        }
        break;
      }
      case interpreter::TargetKind::kPointed: {
        std::optional<std::string> id =
            pointed_robot(c.user, c.pointing_yaw, candidates(), config.allocation);
        if (id) {
          out.push_back(*id);
        } else {
          *why = "no robot where the user points";
        }
        break;
      }
      case interpreter::TargetKind::kAll:
        for (auto& [id, r] : robots) {
          if (r.alive && r.have_state) out.push_back(id);
        }
        if (out.empty()) *why = "no robot in the fleet";
        break;
      case interpreter::TargetKind::kNearest:
      case interpreter::TargetKind::kDefault:
        break;  // decided by bids
    }
    return out;
  }

  void hold(const FleetCommand& c, bool stop) {
    std::string why;
    std::vector<std::string> targets;
    const interpreter::TargetKind kind = c.command.target.kind;
    if (kind == interpreter::TargetKind::kNearest || kind == interpreter::TargetKind::kDefault) {
      // The robot nearest the user, busy or not: stop and cancel address what the user sees.
      double best = 0.0;
      for (const Candidate& cand : candidates()) {
        if (!cand.alive) continue;
        const double d = std::hypot(cand.pose.x - c.user.x, cand.pose.y - c.user.y);
        if (targets.empty() || d < best) {
          targets = {cand.robot_id};
          best = d;
        }
      }
      if (targets.empty()) why = "no robot in the fleet";
    } else {
      targets = addressed(c, &why);
    }
    if (targets.empty()) {
      emit(FleetEvent::Kind::kCommandRejected, "", "", c.command.action + ": " + why);
      return;
    }
    if (stop) {
      // The stop orders go out before anything else this step writes.
      if (kind == interpreter::TargetKind::kAll) {
        (void)stops.write(StopOrder{"*", ++stop_seq, "stop from " + c.source_user});
      } else {
        for (const std::string& id : targets) {
          (void)stops.write(StopOrder{id, ++stop_seq, "stop from " + c.source_user});
        }
      }
    }
    for (const std::string& id : targets) {
      Robot& r = robots[id];
      Assignment a;
      a.robot_id = id;
      a.seq = r.next_assignment_seq++;
      a.action = stop ? "stop" : "cancel";
      a.goal = r.state.pose;
      a.path.robot_id = id;
      (void)assignments.write(a);
      ++stats.assignments;
      schedule.remove(id);
      for (Task& t : tasks) {
        if (t.view.robot_id == id && !is_terminal(t.view.state)) {
          t.view.state = TaskState::kStopped;
          emit(stop ? FleetEvent::Kind::kStopped : FleetEvent::Kind::kCancelled, id, t.view.task_id,
               c.command.action + " from " + c.source_user);
        }
      }
      if (stop) emit(FleetEvent::Kind::kStopped, id, "", "stop order sent");
    }
  }

  // --- planning and assignment -------------------------------------------------------------

  Result<planner::Goal> goal_for(const FleetCommand& c, const Robot& r) {
    Result<planner::Action> action = planner::parse_action(c.command.action);
    if (!action) return action.error();
    planner::GoalRequest req;
    req.action = action.value();
    req.user = c.user;
    req.robot = r.state.pose;
    req.distance = number_param(c.command, "distance");
    req.angle = number_param(c.command, "angle");
    req.max_range = number_param(c.command, "max_range");
    req.pointing_yaw = c.pointing_yaw;
    if (const interpreter::Parameter* side = find_param(c.command, "side")) {
      Result<planner::Side> s = planner::parse_side(side->value.text);
      if (s) req.side = s.value();
    }
    if (c.command.action == "move_right") req.side = planner::Side::kRight;
    planner::GoalConfig goals = config.goals;
    goals.footprint_radius = r.state.footprint_radius;
    return planner::resolve_goal(req, *map, goals);
  }

  std::vector<planner::DiscObstacle> parked_discs(const std::string& except) {
    std::vector<planner::DiscObstacle> discs;
    for (auto& [id, r] : robots) {
      if (id == except || !r.alive || !r.have_state) continue;
      bool scheduled = false;
      for (const planner::ScheduledPath& p : schedule.entries())
        scheduled = scheduled || p.path.robot_id == id;
      if (!scheduled) discs.push_back({{r.state.pose.x, r.state.pose.y}, r.state.footprint_radius});
    }
    return discs;
  }

  // Plans the task for its robot and writes the assignment; false (and the task failed) when
  // no path or no schedule slot exists.
  bool plan_and_assign(Task& t, const std::string& robot_id, const Pose2D& goal) {
    Robot& r = robots[robot_id];
    const Pose2D start = r.state.pose;
    TimedPath timed;
    if (std::hypot(goal.x - start.x, goal.y - start.y) < 0.05) {
      timed = planner::time_path({start, goal}, config.planner.timing);
    } else {
      Result<planner::PlannedPath> planned =
          path_planner->plan(start, goal, parked_discs(robot_id));
      if (!planned) {
        fail(t, robot_id, planned.error().message);
        return false;
      }
      timed = planned.value().timed;
    }
    timed.robot_id = robot_id;
    schedule.remove(robot_id);
    planner::ScheduledPath candidate{timed, r.state.footprint_radius, now};
    Result<planner::TrafficSchedule::Negotiation> slot = schedule.negotiate(candidate);
    if (!slot) {
      fail(t, robot_id, slot.error().message);
      return false;
    }
    const planner::ScheduledPath& accepted = slot.value().accepted;
    const double delay = accepted.path.empty() || timed.empty()
                             ? 0.0
                             : accepted.path.points.front().time_s - timed.points.front().time_s;
    Assignment a;
    a.robot_id = robot_id;
    a.seq = r.next_assignment_seq++;
    a.task_id = t.view.task_id;
    a.action = t.view.action;
    a.goal = goal;
    a.path = timed;
    a.start_delay_s = std::max(0.0, delay);
    if (Status s = assignments.write(a); !s) {
      fail(t, robot_id, s.error().message);
      return false;
    }
    ++stats.assignments;
    t.view.robot_id = robot_id;
    t.view.goal = goal;
    t.view.state = TaskState::kIdle;
    t.assignment_seq = a.seq;
    t.assigned_s = now;
    t.duration_s = a.start_delay_s + timed.duration_s();
    std::string message = "path " + std::to_string(timed.points.size()) + " points, " +
                          std::to_string(timed.duration_s()) + " s";
    if (slot.value().wait) message += ", waits " + std::to_string(a.start_delay_s) + " s";
    emit(FleetEvent::Kind::kAssigned, robot_id, t.view.task_id, message);
    return true;
  }

  void fail(Task& t, const std::string& robot_id, const std::string& why) {
    t.view.state = TaskState::kFailed;
    t.view.robot_id = robot_id;
    schedule.remove(robot_id);
    emit(FleetEvent::Kind::kFailed, robot_id, t.view.task_id, why);
  }

  Task& new_task(const FleetCommand& c, bool stick) {
    Task t;
    t.view.task_id = config.task_prefix + std::to_string(++task_counter);
    t.view.action = c.command.action;
    t.command = c;
    t.stick_to_robot = stick;
    tasks.push_back(std::move(t));
    return tasks.back();
  }

  // Bids: every alive robot (except `exclude`) resolves the goal from its own pose and bids its
  // cost to reach it; the lowest wins.
  bool allocate_by_bids(Task& t, const std::string& exclude) {
    std::vector<Candidate> all = candidates();
    std::vector<Candidate> cands;
    std::vector<double> bids;
    std::vector<Pose2D> goals;
    std::string last_error = "no robot free";
    for (Candidate& c : all) {
      if (c.robot_id == exclude || !c.alive) continue;
      Result<planner::Goal> g =
          t.fixed_goal ? Result<planner::Goal>(planner::Goal{planner::Action::kGoTo, t.view.goal})
                       : goal_for(t.command, robots[c.robot_id]);
      if (!g) {
        last_error = g.error().message;
        continue;
      }
      bids.push_back(bid_cost(c, g.value().pose, config.allocation));
      goals.push_back(g.value().pose);
      cands.push_back(c);
    }
    std::optional<size_t> best = lowest_bid(bids, cands);
    if (!best) {
      t.view.robot_id.clear();
      emit(FleetEvent::Kind::kCommandRejected, "", t.view.task_id,
           t.command.command.action + ": " + last_error);
      t.view.state = TaskState::kFailed;
      return false;
    }
    const std::string winner = cands[*best].robot_id;
    if (Task* running = active_task_of(winner); running && running != &t) {
      // A busy winner drops its current task for this one only when nothing else bid.
      running->view.state = TaskState::kStopped;
      emit(FleetEvent::Kind::kCancelled, winner, running->view.task_id,
           "pre-empted by " + t.view.task_id);
    }
    return plan_and_assign(t, winner, goals[*best]);
  }

  void handle_command(const FleetCommand& c) {
    if (c.command.confidence < config.min_confidence) {
      emit(FleetEvent::Kind::kCommandRejected, "", "",
           c.command.action + ": confidence " + std::to_string(c.command.confidence) +
               " below the minimum");
      return;
    }
    ++stats.commands;
    if (is_stop(c.command.action) || is_cancel(c.command.action)) {
      hold(c, is_stop(c.command.action));
      return;
    }
    if (!planner::parse_action(c.command.action)) {
      emit(FleetEvent::Kind::kCommandRejected, "", "", "unknown action '" + c.command.action + "'");
      return;
    }
    emit(FleetEvent::Kind::kCommandAccepted, "", "", c.command.action + " from " + c.source_user);
    const interpreter::TargetKind kind = c.command.target.kind;
    if (kind == interpreter::TargetKind::kNearest || kind == interpreter::TargetKind::kDefault) {
      Task& t = new_task(c, false);
      allocate_by_bids(t, "");
      return;
    }
    std::string why;
    const std::vector<std::string> targets = addressed(c, &why);
    if (targets.empty()) {
      emit(FleetEvent::Kind::kCommandRejected, "", "", c.command.action + ": " + why);
      return;
    }
    for (const std::string& id : targets) {
      if (Task* running = active_task_of(id)) {
        running->view.state = TaskState::kStopped;
        emit(FleetEvent::Kind::kCancelled, id, running->view.task_id, "replaced by a new command");
      }
      Task& t = new_task(c, true);
      Result<planner::Goal> g = goal_for(c, robots[id]);
      if (!g) {
        fail(t, id, g.error().message);
        continue;
      }
      plan_and_assign(t, id, g.value().pose);
    }
  }

  // --- inputs ------------------------------------------------------------------------------

  void lose(const std::string& id, const std::string& why) {
    auto it = robots.find(id);
    if (it == robots.end() || !it->second.alive) return;
    it->second.alive = false;
    schedule.remove(id);
    emit(FleetEvent::Kind::kRobotLost, id, "", why);
    for (size_t i = 0; i < tasks.size(); ++i) {
      if (tasks[i].view.robot_id != id || is_terminal(tasks[i].view.state)) continue;
      tasks[i].view.reassignments += 1;
      emit(FleetEvent::Kind::kReassigned, id, tasks[i].view.task_id, "robot lost: " + why);
      allocate_by_bids(tasks[i], id);  // `tasks` does not grow here: the reference stays valid
    }
  }

  void read_heartbeats() {
    (void)heartbeats.take([&](const Heartbeat& h, const SampleInfo& info) {
      if (h.robot_id.empty()) return;
      if (!info.alive) {
        lose(h.robot_id, "liveliness lost");
        return;
      }
      if (!info.valid_data) return;
      auto it = robots.find(h.robot_id);
      if (it == robots.end() || !it->second.have_state) return;  // joins with its first state
      touch(h.robot_id);
    });
  }

  void read_statuses() {
    (void)statuses.take([&](const TaskStatus& s, const SampleInfo& info) {
      if (!info.valid_data) return;
      if (Status v = validate(s); !v) return reject_message(s.robot_id, v.error().message);
      auto it = robots.find(s.robot_id);
      if (it == robots.end())
        return reject_message(s.robot_id, "task status from unknown robot '" + s.robot_id + "'");
      Robot& r = it->second;
      if (s.seq <= r.last_status_seq)
        return reject_message(s.robot_id, "stale task status seq " + std::to_string(s.seq));
      r.last_status_seq = s.seq;
      Task* t = find_task(s.task_id);
      if (!t || t->view.robot_id != s.robot_id) {
        return reject_message(s.robot_id,
                              "task status for task '" + s.task_id + "' not assigned to it");
      }
      if (s.assignment_seq < t->assignment_seq || is_terminal(t->view.state)) return;  // superseded
      on_status(*t, s);
    });
  }

  void on_status(Task& t, const TaskStatus& s) {
    const TaskState before = t.view.state;
    t.view.state = s.state;
    switch (s.state) {
      case TaskState::kAcknowledged:
        emit(FleetEvent::Kind::kAcknowledged, s.robot_id, t.view.task_id, "");
        break;
      case TaskState::kDone:
        schedule.remove(s.robot_id);
        emit(FleetEvent::Kind::kDone, s.robot_id, t.view.task_id, s.message);
        break;
      case TaskState::kFailed:
        fail(t, s.robot_id, "robot reports: " + s.message);
        break;
      case TaskState::kStopped:
        schedule.remove(s.robot_id);
        if (before != TaskState::kStopped)
          emit(FleetEvent::Kind::kStopped, s.robot_id, t.view.task_id, s.message);
        break;
      case TaskState::kBlocked: {
        emit(FleetEvent::Kind::kBlocked, s.robot_id, t.view.task_id, s.message);
        if (t.view.replans >= config.max_replans) {
          fail(t, s.robot_id, "blocked after " + std::to_string(t.view.replans) + " replans");
        } else {
          t.view.replans += 1;
          plan_and_assign(t, s.robot_id, t.view.goal);
        }
        break;
      }
      default:
        break;
    }
  }

  void read_states() {
    (void)states.take([&](const RobotState& s, const SampleInfo& info) {
      if (!info.valid_data) return;
      if (Status v = validate(s); !v) return reject_message(s.robot_id, v.error().message);
      auto it = robots.find(s.robot_id);
      if (it != robots.end() && it->second.alive && s.seq <= it->second.last_state_seq) {
        return reject_message(s.robot_id, "stale state seq " + std::to_string(s.seq) +
                                              " <= " + std::to_string(it->second.last_state_seq));
      }
      Robot& r = touch(s.robot_id);
      r.state = s;
      r.have_state = true;
      r.last_state_seq = s.seq;
      r.next_assignment_seq = std::max(r.next_assignment_seq, s.assignment_seq + 1);
      ++stats.states;
      adopt(s);
    });
  }

  // A robot working on a task this coordinator does not know (it restarted): take the task over.
  void adopt(const RobotState& s) {
    if (s.task_id.empty() || is_terminal(s.task_state) || s.task_state == TaskState::kIdle) return;
    if (find_task(s.task_id)) return;
    Task t;
    t.view.task_id = s.task_id;
    t.view.robot_id = s.robot_id;
    t.view.action = s.action;
    t.view.goal = s.goal;
    t.view.state = s.task_state;
    t.assignment_seq = s.assignment_seq;
    t.assigned_s = now;
    t.command.command.action = s.action;
    t.stick_to_robot = true;
    t.fixed_goal = true;
    tasks.push_back(std::move(t));
    emit(FleetEvent::Kind::kAssigned, s.robot_id, s.task_id, "resumed from the robot's state");
  }

  void step(double now_s) {
    now = std::max(now, now_s);
    std::vector<FleetCommand> received;
    (void)commands.take([&](const FleetCommand& c, const SampleInfo& info) {
      if (!info.valid_data) return;
      if (Status v = validate(c); !v) return reject_message("", v.error().message);
      std::uint32_t& last = last_command_seq[c.source_user];
      if (c.seq != 0 && c.seq <= last) {
        return reject_message(
            "", "stale command seq " + std::to_string(c.seq) + " from '" + c.source_user + "'");
      }
      if (c.seq != 0) last = c.seq;
      received.push_back(c);
    });
    // Stops first: before liveliness, statuses and every other command of this step.
    read_heartbeats();
    read_states();
    for (const FleetCommand& c : received) {
      if (is_stop(c.command.action)) handle_command(c);
    }
    read_statuses();
    for (const FleetCommand& c : received) {
      if (!is_stop(c.command.action)) handle_command(c);
    }
    std::vector<std::string> silent;
    for (auto& [id, r] : robots) {
      if (r.alive && now - r.last_heard_s > config.robot_timeout_s) silent.push_back(id);
    }
    for (const std::string& id : silent)
      lose(id, "silent for more than " + std::to_string(config.robot_timeout_s) + " s");
  }
};

Result<std::unique_ptr<Coordinator>> Coordinator::create(
    Participant& participant, std::shared_ptr<const planner::MapGeometry> map,
    const CoordinatorConfig& config) {
  if (!map) return Error{"coordinator: no map"};
  Result<planner::PathPlanner> planner = planner::PathPlanner::create(map, config.planner);
  if (!planner) return planner.error();
  auto commands = msg::TypedReader<FleetCommand>::create(participant);
  if (!commands) return commands.error();
  auto states = msg::TypedReader<RobotState>::create(participant);
  if (!states) return states.error();
  auto statuses = msg::TypedReader<TaskStatus>::create(participant);
  if (!statuses) return statuses.error();
  // Infinite requested lease: compatible with any lease an agent offers.
  auto heartbeats = msg::TypedReader<Heartbeat>::create(participant, topics::heartbeat_qos(0.0));
  if (!heartbeats) return heartbeats.error();
  auto assignments = msg::TypedWriter<Assignment>::create(participant);
  if (!assignments) return assignments.error();
  auto stops = msg::TypedWriter<StopOrder>::create(participant);
  if (!stops) return stops.error();
  auto feedback = msg::TypedWriter<FleetEvent>::create(participant);
  if (!feedback) return feedback.error();
  auto impl = std::make_unique<Impl>(
      config, std::move(map), std::move(planner.value()), std::move(commands.value()),
      std::move(states.value()), std::move(statuses.value()), std::move(heartbeats.value()),
      std::move(assignments.value()), std::move(stops.value()), std::move(feedback.value()));
  return std::unique_ptr<Coordinator>(new Coordinator(std::move(impl)));
}

Coordinator::Coordinator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Coordinator::~Coordinator() = default;

void Coordinator::submit(const FleetCommand& command, double now_s) {
  impl_->now = std::max(impl_->now, now_s);
  if (Status v = validate(command); !v) return impl_->reject_message("", v.error().message);
  impl_->handle_command(command);
}

void Coordinator::step(double now_s) {
  impl_->step(now_s);
}

std::vector<RobotView> Coordinator::robots() const {
  std::vector<RobotView> out;
  for (const auto& [id, r] : impl_->robots) {
    if (r.have_state) out.push_back({r.state, r.alive, r.last_heard_s});
  }
  return out;
}

std::optional<RobotView> Coordinator::robot(const std::string& robot_id) const {
  auto it = impl_->robots.find(robot_id);
  if (it == impl_->robots.end() || !it->second.have_state) return std::nullopt;
  return RobotView{it->second.state, it->second.alive, it->second.last_heard_s};
}

std::vector<TaskView> Coordinator::tasks() const {
  std::vector<TaskView> out;
  for (const Impl::Task& t : impl_->tasks) out.push_back(t.view);
  return out;
}

const std::vector<FleetEvent>& Coordinator::events() const {
  return impl_->events;
}
CoordinatorStats Coordinator::stats() const {
  return impl_->stats;
}

}  // namespace digfleet::fleet
