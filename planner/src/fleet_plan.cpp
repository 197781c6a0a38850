#include "digfleet/planner/fleet_plan.hpp"

#include <chrono>

namespace digfleet::planner {

Result<FleetPlan> plan_fleet(std::shared_ptr<const MapGeometry> map,
                             const std::vector<RobotTask>& tasks, const FleetConfig& config) {
  using Clock = std::chrono::steady_clock;
  auto planner = PathPlanner::create(std::move(map), config.planner);
  if (!planner) return planner.error();
  FleetPlan plan{{}, {}, TrafficSchedule(config.schedule), 0.0, 0.0};
  // Other robots are discs of their footprint plus the schedule's margin and its sampling pad
  // (what find_conflict requires), so a path planned around a parked robot passes the check.
  const double disc = config.planner.footprint_radius + config.schedule.safety_margin +
                      config.planner.timing.max_speed * config.schedule.time_step_s + 1e-3;
  for (size_t k = 0; k < tasks.size(); ++k) {
    const RobotTask& task = tasks[k];
    std::vector<DiscObstacle> others;
    for (size_t j = 0; j < tasks.size(); ++j) {
      if (j == k) continue;
      const Pose2D& p = j < k ? tasks[j].goal : tasks[j].start;  // parked or not yet moving
      others.push_back({{p.x, p.y}, disc});
    }
    const auto t0 = Clock::now();
    auto path = planner->plan(task.start, task.goal, others);
    const auto t1 = Clock::now();
    plan.planning_time_s += std::chrono::duration<double>(t1 - t0).count();
    if (!path) return Error{"robot '" + task.robot_id + "': " + path.error().message};
    ScheduledPath candidate;
    candidate.path = std::move(path->timed);
    candidate.path.robot_id = task.robot_id;
    candidate.footprint_radius = config.planner.footprint_radius;
    auto negotiated = plan.schedule.negotiate(candidate);
    plan.deconfliction_time_s += std::chrono::duration<double>(Clock::now() - t1).count();
    if (!negotiated) return Error{"robot '" + task.robot_id + "': " + negotiated.error().message};
    plan.paths.push_back(negotiated->accepted);
    if (negotiated->wait) plan.waits.push_back(*negotiated->wait);
  }
  return plan;
}

}  // namespace digfleet::planner
