// DirectFleet: the fleet driver in-process without DDS. Target resolution (nearest, all, named,
// pointed), the planner's goal rules and OMPL paths with the other robots as discs, and sim2d's
// regulated pure pursuit writing the World's robot velocities. Stop halts every addressed robot
// at once (brakes along the current arc); cancel ends the addressed robots' tasks the same way.

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "digfleet/planner/goals.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/scenarios/fleet_driver.hpp"
#include "drive_rules.hpp"

namespace digfleet::scenarios {
namespace {

double param_number(const interpreter::Command& c, const char* name, double fallback) {
  const interpreter::Parameter* p = c.find(name);
  return p && p->value.is_number ? p->value.number : fallback;
}
std::string param_text(const interpreter::Command& c, const char* name) {
  const interpreter::Parameter* p = c.find(name);
  return p && !p->value.is_number ? p->value.text : std::string();
}

class DirectFleet final : public FleetDriver {
 public:
  DirectFleet(sim2d::World& world, DirectFleetConfig config,
              std::shared_ptr<const planner::MapGeometry> geometry)
      : world_(world), config_(config), geometry_(std::move(geometry)) {
    for (const sim2d::RobotId id : world_.robots()) {
      Robot r;
      r.id = id;
      r.name = world_.robot(id).value().name;
      const sim2d::RobotConfig body = world_.robot_config(id).value();
      r.radius = body.radius;
      r.follower = sim2d::PathFollower(pursuit_for(body));
      robots_.push_back(std::move(r));
    }
  }

  std::vector<std::string> submit(const FleetRequest& request, double now_s) override {
    const interpreter::Command& c = request.command;
    users_[request.user] = request.user_pose;
    const std::vector<Robot*> addressed = resolve_target(request, now_s);
    if (addressed.empty()) return {};
    std::vector<std::string> names;
    for (Robot* r : addressed) names.push_back(r->name);
    log(now_s, "command-accepted", join(names), c.action + " from " + request.user);
    if (c.action == "stop" || c.action == "cancel") {
      for (Robot* r : addressed) halt(*r, now_s, c.action);
      return names;
    }
    const Result<planner::Action> action = planner::parse_action(c.action);
    if (!action) {
      log(now_s, "command-rejected", join(names), action.error().message);
      return {};
    }
    for (Robot* r : addressed) start_task(*r, *action, request, now_s);
    return names;
  }

  void update_user(const std::string& user, const Pose2D& pose) override { users_[user] = pose; }

  void update(double now_s, double dt_s) override {
    for (Robot& r : robots_) {
      const sim2d::RobotState state = world_.robot(r.id).value();
      if (r.follow_user && r.status == "moving") refollow(r, state.pose, now_s);
      if (r.align) {
        // Turn in place towards the path's first heading before pure pursuit takes over (it
        // cannot turn on the spot and would creep forwards into whatever it faces).
        const double error = planner::wrap_angle(*r.align - state.pose.yaw);
        if (std::abs(error) > kAlignToleranceRad) {
          const double rate = std::clamp(2.0 * error, -r.follower.config().max_turn_rate,
                                         r.follower.config().max_turn_rate);
          (void)world_.set_velocity(r.id, 0.0, rate);
          continue;
        }
        r.align.reset();
        r.follower.set_path(r.pending);
      }
      if (r.follower.status() == sim2d::PathFollower::Status::kIdle) continue;
      const double clearance =
          world_.obstacle_distance({state.pose.x, state.pose.y}, 2.0) - r.radius;
      const sim2d::VelocityCommand v = r.follower.update(state.pose, state.speed, dt_s, clearance);
      (void)world_.set_velocity(r.id, v.speed, v.turn_rate);
      const auto status = r.follower.status();
      if (r.status == "moving" && status == sim2d::PathFollower::Status::kReached && !r.reached) {
        r.reached = true;
        ++goals_reached_;
        log(now_s, "done", r.name, r.action + " goal reached");
        r.status = r.follow_user ? "moving" : "reached";
        if (!r.follow_user) r.follower = sim2d::PathFollower(r.follower.config());
      }
    }
  }

  std::vector<RobotSnapshot> robots() const override {
    std::vector<RobotSnapshot> out;
    for (const Robot& r : robots_) {
      RobotSnapshot s;
      s.name = r.name;
      s.pose = world_.robot(r.id).value().pose;
      s.status = r.status;
      s.action = r.action;
      s.has_goal = r.has_goal;
      s.goal = r.goal;
      s.path = r.follower.path();
      out.push_back(std::move(s));
    }
    return out;
  }

  std::vector<FleetLogEvent> take_events() override {
    std::vector<FleetLogEvent> out;
    out.swap(events_);
    return out;
  }
  int goals_reached() const override { return goals_reached_; }
  bool busy() const override {
    return std::any_of(robots_.begin(), robots_.end(), [](const Robot& r) {
      return r.status == "moving" || r.follower.status() == sim2d::PathFollower::Status::kStopping;
    });
  }

 private:
  struct Robot {
    sim2d::RobotId id;
    std::string name;
    double radius = 0.3;
    sim2d::PathFollower follower;
    std::string status = "idle";
    std::string action;
    bool has_goal = false;
    Pose2D goal;
    bool follow_user = false;  // a follow task: re-planned as the user moves
    std::string user;
    Pose2D user_at_plan;
    double follow_distance = 1.5;
    double last_plan_s = -1e9;
    bool reached = false;         // the current path's goal was reached (logged once)
    std::optional<double> align;  // rad, heading to turn to in place before `pending` starts
    TimedPath pending;
  };

  sim2d::PursuitConfig pursuit_for(const sim2d::RobotConfig& body) const {
    return scenarios::pursuit_for(config_.pursuit, body);
  }

  static std::string join(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
    return out;
  }

  void log(double t, const std::string& kind, const std::string& robot,
           const std::string& message) {
    events_.push_back({t, kind, robot, message});
  }

  std::vector<Robot*> resolve_target(const FleetRequest& request, double now_s) {
    const interpreter::Target& target = request.command.target;
    std::vector<Robot*> out;
    const Pose2D& u = request.user_pose;
    switch (target.kind) {
      case interpreter::TargetKind::kAll:
        for (Robot& r : robots_) out.push_back(&r);
        break;
      case interpreter::TargetKind::kNamed:
        for (Robot& r : robots_) {
          if (r.name == target.name) out.push_back(&r);
        }
        break;
      case interpreter::TargetKind::kPointed:
      case interpreter::TargetKind::kNearest:
      case interpreter::TargetKind::kDefault: {
        const bool pointed = target.kind == interpreter::TargetKind::kPointed;
        Robot* best = nullptr;
        double best_score = 1e300;
        for (Robot& r : robots_) {
          const Pose2D p = world_.robot(r.id).value().pose;
          const double d = std::hypot(p.x - u.x, p.y - u.y);
          double score = d;
          if (pointed) {
            const double off = std::abs(
                planner::wrap_angle(std::atan2(p.y - u.y, p.x - u.x) - request.pointing_yaw));
            if (off > config_.pointing_tolerance_rad) continue;
            score = off;
          }
          if (score < best_score) {
            best_score = score;
            best = &r;
          }
        }
        if (best) out.push_back(best);
        break;
      }
    }
    if (out.empty()) {
      log(now_s, "command-rejected", "",
          request.command.action + ": no robot is " + interpreter::target_string(target));
    }
    return out;
  }

  void halt(Robot& r, double now_s, const std::string& why) {
    r.follow_user = false;
    r.align.reset();
    if (r.follower.status() == sim2d::PathFollower::Status::kTracking) r.follower.stop();
    r.status = "stopped";
    r.action = why;
    log(now_s, "stopped", r.name, why);
  }

  std::vector<planner::DiscObstacle> other_robots(const Robot& self) const {
    std::vector<planner::DiscObstacle> discs;
    for (const Robot& r : robots_) {
      if (&r == &self) continue;
      const Pose2D p = world_.robot(r.id).value().pose;
      discs.push_back({{p.x, p.y}, r.radius + config_.robot_clearance_m});
    }
    const Pose2D me = world_.robot(self.id).value().pose;
    for (const auto& [user, pose] : users_) {
      // A user already within reach of the robot is left out (the plan would start in collision).
      if (std::hypot(pose.x - me.x, pose.y - me.y) <= config_.person_radius_m + self.radius)
        continue;
      discs.push_back({{pose.x, pose.y}, config_.person_radius_m});
    }
    return discs;
  }

  bool plan_to(Robot& r, const planner::GoalRequest& goal_request, double now_s) {
    planner::GoalConfig goals;
    goals.footprint_radius = r.radius;
    const Result<planner::Goal> goal = planner::resolve_goal(goal_request, *geometry_, goals);
    if (!goal) {
      fail(r, now_s, goal.error().message);
      return false;
    }
    planner::PlannerConfig pc;
    pc.footprint_radius = r.radius;
    pc.time_budget_s = config_.planning_budget_s;
    pc.timing.max_speed = r.follower.config().max_speed;
    Result<planner::PathPlanner> planner = planner::PathPlanner::create(geometry_, pc);
    if (!planner) {
      fail(r, now_s, planner.error().message);
      return false;
    }
    const Pose2D start = world_.robot(r.id).value().pose;
    Result<planner::PlannedPath> path = planner->plan(start, goal->pose, other_robots(r));
    if (!path) {
      fail(r, now_s, path.error().message);
      return false;
    }
    TimedPath timed = path->timed;
    timed.robot_id = r.name;
    r.reached = false;
    r.follower = sim2d::PathFollower(r.follower.config());
    const double heading = first_heading(timed, start);
    if (std::abs(planner::wrap_angle(heading - start.yaw)) > kAlignToleranceRad) {
      r.align = heading;
      r.pending = timed;
    } else {
      r.align.reset();
      r.follower.set_path(timed);
    }
    r.has_goal = true;
    r.goal = goal->pose;
    r.status = "moving";
    r.last_plan_s = now_s;
    return true;
  }

  void fail(Robot& r, double now_s, const std::string& message) {
    r.status = "failed";
    r.follow_user = false;
    if (r.follower.status() == sim2d::PathFollower::Status::kTracking) r.follower.stop();
    log(now_s, "failed", r.name, message);
  }

  void start_task(Robot& r, planner::Action action, const FleetRequest& request, double now_s) {
    const interpreter::Command& c = request.command;
    planner::GoalRequest g;
    g.action = action;
    g.user = request.user_pose;
    g.robot = world_.robot(r.id).value().pose;
    g.distance = param_number(c, "distance", 0.0);
    g.angle = param_number(c, "angle", 0.0) * std::numbers::pi / 180.0;
    g.pointing_yaw = request.pointing_yaw;
    g.max_range = param_number(c, "max_range", 0.0);
    if (param_text(c, "side") == "right") g.side = planner::Side::kRight;
    r.action = c.action;
    r.follow_user = action == planner::Action::kFollow;
    r.user = request.user;
    r.user_at_plan = request.user_pose;
    r.follow_distance = g.distance;
    if (plan_to(r, g, now_s)) {
      log(now_s, "assigned", r.name,
          c.action + " to (" + std::to_string(r.goal.x).substr(0, 6) + ", " +
              std::to_string(r.goal.y).substr(0, 6) + ")");
    }
  }

  void refollow(Robot& r, const Pose2D& robot_pose, double now_s) {
    const auto it = users_.find(r.user);
    if (it == users_.end()) return;
    const Pose2D& u = it->second;
    if (std::hypot(u.x - r.user_at_plan.x, u.y - r.user_at_plan.y) <
            config_.follow_replan_distance_m ||
        now_s - r.last_plan_s < 1.0) {
      return;
    }
    planner::GoalRequest g;
    g.action = planner::Action::kFollow;
    g.user = u;
    g.robot = robot_pose;
    g.distance = r.follow_distance;
    r.user_at_plan = u;
    plan_to(r, g, now_s);
  }

  sim2d::World& world_;
  DirectFleetConfig config_;
  std::shared_ptr<const planner::MapGeometry> geometry_;
  std::vector<Robot> robots_;
  std::map<std::string, Pose2D> users_;
  std::vector<FleetLogEvent> events_;
  int goals_reached_ = 0;
};

}  // namespace

Result<std::unique_ptr<FleetDriver>> make_direct_fleet(sim2d::World& world,
                                                       const DirectFleetConfig& config) {
  Result<planner::MapGeometry> geometry = planner::MapGeometry::build(world.map());
  if (!geometry) return geometry.error();
  // OMPL takes a seed only before its first random number: the first fleet of a process seeds it.
  static const bool seeded = [&] {
    planner::set_random_seed(config.seed);
    return true;
  }();
  (void)seeded;
  auto shared = std::make_shared<const planner::MapGeometry>(std::move(geometry.value()));
  return std::unique_ptr<FleetDriver>(std::make_unique<DirectFleet>(world, config, shared));
}

}  // namespace digfleet::scenarios
