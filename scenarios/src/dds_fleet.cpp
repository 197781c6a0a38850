// DdsFleet: the fleet driver over digfleet::fleet::InProcessFleet. Every command goes to the
// coordinator on the DDS command topic; the coordinator addresses the robots (named, pointed,
// bids for nearest, all), plans and writes assignments and stop orders; each robot's agent
// drives a WorldDrive (turn in place, then sim2d's regulated pure pursuit) on the runner's World
// and reports its statuses and states back over DDS. The fleet is stepped with the world's
// simulated time; the robots a command addressed come from what the coordinator wrote in the
// round that read it (assignments on the assignment topic, failures in its events), the robots'
// statuses from its events. One participant, loopback, no multicast, no peers, a partition unique
// to the fleet (InProcessFleet's isolation), so parallel runs never see each other.

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "digfleet/fleet/drive.hpp"
#include "digfleet/fleet/endpoints.hpp"
#include "digfleet/fleet/in_process.hpp"
#include "digfleet/planner/goals.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/scenarios/fleet_driver.hpp"
#include "drive_rules.hpp"

namespace digfleet::scenarios {
namespace {

// A robot of the runner's World as the fleet's Drive: turns in place towards the path's first
// heading (pure pursuit cannot turn on the spot and would creep into whatever it faces), then
// sim2d's PathFollower sets the robot's velocity; the runner steps the world after the update.
class WorldDrive final : public fleet::Drive {
 public:
  WorldDrive(sim2d::World& world, sim2d::RobotId id, const sim2d::PursuitConfig& pursuit,
             double radius)
      : world_(world), id_(id), follower_(pursuit), radius_(radius) {}

  void set_path(const TimedPath& path) override {
    follower_ = sim2d::PathFollower(follower_.config());
    align_.reset();
    stopped_ = false;
    path_ = path;
    path_length_ = 0.0;
    for (std::size_t i = 1; i < path.points.size(); ++i) {
      path_length_ += std::hypot(path.points[i].pose.x - path.points[i - 1].pose.x,
                                 path.points[i].pose.y - path.points[i - 1].pose.y);
    }
    if (path.empty()) return;
    const Pose2D start = pose();
    const double heading = first_heading(path, start);
    if (std::abs(planner::wrap_angle(heading - start.yaw)) > kAlignToleranceRad) {
      align_ = heading;
    } else {
      follower_.set_path(path);
    }
  }

  void stop() override {
    if (align_) (void)world_.set_velocity(id_, 0.0, 0.0);
    align_.reset();
    if (follower_.status() == sim2d::PathFollower::Status::kTracking) follower_.stop();
    stopped_ = true;
  }

  void update(double dt_s) override {
    const sim2d::RobotState state = world_.robot(id_).value();
    if (align_) {
      const double error = planner::wrap_angle(*align_ - state.pose.yaw);
      if (std::abs(error) > kAlignToleranceRad) {
        const double limit = follower_.config().max_turn_rate;
        (void)world_.set_velocity(id_, 0.0, std::clamp(2.0 * error, -limit, limit));
        return;
      }
      align_.reset();
      follower_.set_path(path_);
    }
    if (follower_.status() == sim2d::PathFollower::Status::kIdle) return;
    const double clearance = world_.obstacle_distance({state.pose.x, state.pose.y}, 2.0) - radius_;
    const sim2d::VelocityCommand v = follower_.update(state.pose, state.speed, dt_s, clearance);
    (void)world_.set_velocity(id_, v.speed, v.turn_rate);
  }

  fleet::DriveState state() const override {
    fleet::DriveState d;
    const sim2d::RobotState s = world_.robot(id_).value();
    d.pose = s.pose;
    d.speed = s.speed;
    d.turn_rate = s.turn_rate;
    using F = sim2d::PathFollower::Status;
    using D = fleet::DriveState::Status;
    if (align_) {
      d.status = D::kMoving;
      return d;
    }
    switch (follower_.status()) {
      case F::kIdle:
        d.status = stopped_ ? D::kStopped : D::kIdle;
        break;
      case F::kTracking:
        d.status = D::kMoving;
        break;
      case F::kStopping:
      case F::kStopped:
        d.status = D::kStopped;
        break;
      case F::kReached:
        d.status = D::kReached;
        d.progress = 1.0;
        break;
    }
    if (d.status == D::kMoving && path_length_ > 0.0) {
      d.progress = std::clamp(1.0 - follower_.remaining() / path_length_, 0.0, 1.0);
    }
    return d;
  }

  double footprint_radius() const override { return radius_; }
  double max_speed() const override { return follower_.config().max_speed; }
  const TimedPath& path() const { return path_; }

 private:
  Pose2D pose() const { return world_.robot(id_).value().pose; }

  sim2d::World& world_;
  sim2d::RobotId id_;
  sim2d::PathFollower follower_;
  double radius_;
  TimedPath path_;
  double path_length_ = 0.0;
  std::optional<double> align_;  // rad, heading to turn to in place before the path starts
  bool stopped_ = false;
};

class DdsFleet final : public FleetDriver {
 public:
  DdsFleet(sim2d::World& world, DdsFleetConfig config, std::unique_ptr<fleet::InProcessFleet> f)
      : world_(world), config_(config), fleet_(std::move(f)) {}

  Status add_robots() {
    Result<std::unique_ptr<fleet::FleetMonitor>> monitor =
        fleet::FleetMonitor::create(fleet_->participant());
    if (!monitor) return monitor.error();
    monitor_ = std::move(monitor.value());
    for (const sim2d::RobotId id : world_.robots()) {
      const std::string name = world_.robot(id).value().name;
      const sim2d::RobotConfig body = world_.robot_config(id).value();
      auto drive =
          std::make_unique<WorldDrive>(world_, id, pursuit_for(config_.pursuit, body), body.radius);
      WorldDrive* raw = drive.get();
      if (Status st = fleet_->add_robot(name, std::move(drive)); !st) return st;
      Robot r;
      r.name = name;
      r.drive = raw;
      robots_.push_back(std::move(r));
    }
    // The agents' first states reach the coordinator: every robot has joined before a command.
    fleet_->step(0.0);
    read_events();
    return Status::success();
  }

  std::vector<std::string> submit(const FleetRequest& request, double now_s) override {
    (void)now_s;  // the fleet's clock is the world's: update() stepped it to now
    users_[request.user] = request.user_pose;
    const std::vector<std::string> names = send(request);
    for (const std::string& n : names) {
      Robot* r = find(n);
      if (!r) continue;
      r->follow.reset();
      if (request.command.action == "follow" && r->status == "moving") {
        r->follow = Follow{request, request.user_pose, fleet_->time_s()};
      }
    }
    return names;
  }

  void update_user(const std::string& user, const Pose2D& pose) override { users_[user] = pose; }

  void update(double now_s, double dt_s) override {
    refollow();
    // The fleet's clock ends the step where the world's will be after it steps.
    fleet_->step(std::max(0.0, now_s + dt_s - fleet_->time_s()));
    read_events();
  }

  std::vector<RobotSnapshot> robots() const override {
    std::vector<RobotSnapshot> out;
    for (const Robot& r : robots_) {
      out.push_back(
          {r.name, r.drive->state().pose, r.status, r.action, r.has_goal, r.goal, r.drive->path()});
    }
    return out;
  }

  std::vector<FleetLogEvent> take_events() override { return std::exchange(log_, {}); }
  int goals_reached() const override { return goals_reached_; }
  bool busy() const override {
    return std::any_of(robots_.begin(), robots_.end(), [](const Robot& r) {
      return r.status == "moving" || std::abs(r.drive->state().speed) > 1e-3;
    });
  }

 private:
  struct Follow {
    FleetRequest request;  // the user's follow command, re-sent as the user moves
    Pose2D user_at_plan;
    double last_plan_s = 0.0;
  };
  struct Robot {
    std::string name;
    WorldDrive* drive = nullptr;  // owned by the robot's agent
    std::string status = "idle";  // idle | moving | reached | stopped | failed
    std::string action;
    bool has_goal = false;
    Pose2D goal;
    std::optional<Follow> follow;
  };

  Robot* find(const std::string& name) {
    for (Robot& r : robots_) {
      if (r.name == name) return &r;
    }
    return nullptr;
  }

  // Writes the command on the command topic and runs a coordinator round at the current time
  // (it reads the command, addresses robots and writes their assignments or stop orders; the
  // agents take them in the next step). The robots addressed are those the round's events name.
  std::vector<std::string> send(const FleetRequest& request) {
    fleet::FleetCommand c;
    c.command = request.command;
    c.source_user = request.user.empty() ? "user" : request.user;
    c.user = request.user_pose;
    c.pointing_yaw = request.pointing_yaw;
    const std::size_t first = fleet_->events().size();
    (void)monitor_->take_assignments();  // earlier rounds' (replans, re-sent follows)
    if (Status st = fleet_->submit(c); !st) {
      log_.push_back({fleet_->time_s(), "command-rejected", "", st.error().message});
      return {};
    }
    fleet_->coordinator().step(fleet_->time_s());
    // Addressed: the robots that got an assignment (a task, or a stop or cancel that holds them)
    // in this round, and those whose task failed before one was written (no path).
    std::vector<std::string> names;
    auto add = [&](const std::string& robot) {
      if (!robot.empty() && std::find(names.begin(), names.end(), robot) == names.end())
        names.push_back(robot);
    };
    for (const fleet::Assignment& a : monitor_->take_assignments()) add(a.robot_id);
    const std::vector<fleet::FleetEvent>& events = fleet_->events();
    for (std::size_t i = first; i < events.size(); ++i) {
      if (events[i].kind == fleet::FleetEvent::Kind::kFailed) add(events[i].robot_id);
    }
    read_events();
    return names;
  }

  // The coordinator's new events: the robots' statuses, goals and the log.
  void read_events() {
    const std::vector<fleet::FleetEvent>& events = fleet_->events();
    using K = fleet::FleetEvent::Kind;
    for (; next_event_ < events.size(); ++next_event_) {
      const fleet::FleetEvent& e = events[next_event_];
      log_.push_back({e.time_s, std::string(fleet::event_kind_name(e.kind)), e.robot_id,
                      e.task_id.empty() ? e.message : e.task_id + ": " + e.message});
      Robot* r = e.robot_id.empty() ? nullptr : find(e.robot_id);
      if (!r) continue;
      switch (e.kind) {
        case K::kAssigned:
          r->status = "moving";
          for (const fleet::TaskView& t : fleet_->tasks()) {
            if (t.task_id != e.task_id) continue;
            r->action = t.action;
            r->goal = t.goal;
            r->has_goal = true;
          }
          break;
        case K::kDone:
          // A follow task goes on as the user moves (the direct driver's rule too).
          r->status = r->follow ? "moving" : "reached";
          ++goals_reached_;
          break;
        case K::kFailed:
          r->status = "failed";
          r->follow.reset();
          break;
        case K::kStopped:
        case K::kCancelled:
          // A follow task re-sent as the user moves replaces its predecessor: still moving.
          if (e.message == "replaced by a new command") break;
          r->status = "stopped";
          r->follow.reset();
          if (e.task_id.empty()) r->action = "stop";
          break;
        default:
          break;
      }
    }
  }

  // A follow task is resolved once by the coordinator: the driver re-sends the user's follow
  // command, addressed to the same robot, once the user has moved far enough.
  void refollow() {
    for (Robot& r : robots_) {
      if (!r.follow) continue;
      Follow& f = *r.follow;
      const auto it = users_.find(f.request.user);
      if (it == users_.end()) continue;
      const Pose2D& u = it->second;
      if (std::hypot(u.x - f.user_at_plan.x, u.y - f.user_at_plan.y) <
              config_.follow_replan_distance_m ||
          fleet_->time_s() - f.last_plan_s < 1.0) {
        continue;
      }
      FleetRequest again = f.request;
      again.user_pose = u;
      again.command.target = {interpreter::TargetKind::kNamed, r.name};
      f.user_at_plan = u;
      f.last_plan_s = fleet_->time_s();
      const Follow keep = f;
      send(again);
      if (r.status == "moving" || r.status == "reached") r.follow = keep;
    }
  }

  sim2d::World& world_;
  DdsFleetConfig config_;
  std::unique_ptr<fleet::InProcessFleet> fleet_;
  std::unique_ptr<fleet::FleetMonitor> monitor_;  // reads the assignment topic
  std::vector<Robot> robots_;
  std::map<std::string, Pose2D> users_;
  std::vector<FleetLogEvent> log_;
  std::size_t next_event_ = 0;
  int goals_reached_ = 0;
};

}  // namespace

Result<std::unique_ptr<FleetDriver>> make_dds_fleet(sim2d::World& world,
                                                    const DdsFleetConfig& config) {
  // OMPL takes a seed only before its first random number: the first fleet of a process seeds it.
  static const bool seeded = [&] {
    planner::set_random_seed(config.seed);
    return true;
  }();
  (void)seeded;
  fleet::InProcessFleetConfig fc;
  fc.dds.domain = config.domain;
  double radius = 0.0;
  double speed = 1e9;
  for (const sim2d::RobotId id : world.robots()) {
    const sim2d::RobotConfig body = world.robot_config(id).value();
    radius = std::max(radius, body.radius);
    speed = std::min(speed, pursuit_for(config.pursuit, body).max_speed);
  }
  if (radius > 0.0) fc.coordinator.planner.footprint_radius = radius;
  if (speed < 1e9) fc.coordinator.planner.timing.max_speed = speed;
  fc.coordinator.planner.time_budget_s = config.planning_budget_s;
  fc.coordinator.allocation.pointing_tolerance = config.pointing_tolerance_rad;
  Result<std::unique_ptr<fleet::InProcessFleet>> made =
      fleet::InProcessFleet::create(world.map(), fc);
  if (!made) return made.error();
  auto driver = std::make_unique<DdsFleet>(world, config, std::move(made.value()));
  if (Status st = driver->add_robots(); !st) return st.error();
  return std::unique_ptr<FleetDriver>(std::move(driver));
}

}  // namespace digfleet::scenarios
