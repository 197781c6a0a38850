#pragma once
// Prioritized planning for several robots at once: in task order, each robot plans with the
// robots that have not moved yet (their starts) and those already parked (earlier robots' goals)
// as disc obstacles, then negotiates its timed path into the traffic schedule, waiting at its
// start for the earlier robots where their paths cross in space and time.

#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/planner/geometry.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/planner/traffic.hpp"

namespace digfleet::planner {

struct RobotTask {
  std::string robot_id;
  Pose2D start;  // m, m, rad
  Pose2D goal;   // m, m, rad
};

struct FleetConfig {
  PlannerConfig planner;  // the footprint radius applies to every robot
  ScheduleConfig schedule;
};

struct FleetPlan {
  std::vector<ScheduledPath> paths;   // in task order, waits included
  std::vector<Wait> waits;            // who waits for whom
  TrafficSchedule schedule;           // holds `paths`
  double planning_time_s = 0.0;       // s, path planning (all robots)
  double deconfliction_time_s = 0.0;  // s, schedule negotiation (all robots)
};

// Error: "robot 'ID': <planner or schedule reason>" for the first robot that fails.
Result<FleetPlan> plan_fleet(std::shared_ptr<const MapGeometry> map,
                             const std::vector<RobotTask>& tasks, const FleetConfig& config = {});

}  // namespace digfleet::planner
