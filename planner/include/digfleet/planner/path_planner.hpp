#pragma once
// OMPL planning for one disc-footprint robot on a MapGeometry: SE(2) (a differential drive that
// turns in place) or Reeds-Shepp (car-like, forward and reverse, bounded turning radius) state
// space, validity from the map's clearance at the footprint radius, a time budget, path
// simplification and smoothing, and the planner chosen by name with OMPL parameters. OMPL stays
// behind a pimpl: this header does not include it.
//
// Failures are values; the message starts with the reason: "start in collision", "goal in
// collision", "goal unreachable" (the grid proves no path exists), "time budget exhausted",
// "unknown planner", "unknown parameter".

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/planner/geometry.hpp"
#include "digfleet/planner/timing.hpp"

namespace digfleet::planner {

enum class StateSpaceKind {
  kSE2,         // position + yaw, straight-line interpolation; the robot turns in place at corners
  kReedsShepp,  // Reeds-Shepp curves of the turning radius, forward and reverse
};

struct PlannerConfig {
  std::string planner = "rrtconnect";         // one of planner_names(), case-insensitive
  std::map<std::string, std::string> params;  // OMPL planner parameters, e.g. {"range", "2.0"}
  StateSpaceKind space = StateSpaceKind::kSE2;
  double footprint_radius = 0.3;  // m, the robot's disc; states need clearance >= this
  double turning_radius = 0.5;    // m, Reeds-Shepp only
  double time_budget_s = 1.0;     // s, the most time the planner may search
  // s, asymptotically optimal planners (rrtstar, prmstar, bitstar) refine their first solution
  // this long (within the budget); 0 stops them at the first solution, like rrtconnect.
  double optimize_time_s = 0.0;
  // Independent searches (SE(2) only) within the budget; the shortest simplified path wins. More
  // attempts escape a bad homotopy class (the wrong side of a shelf row) at a linear cost.
  int attempts = 1;
  double simplify_time_s = 0.02;  // s, shortcutting and B-spline smoothing budget
  bool simplify = true;
  double check_resolution = 0.05;  // m, motion validity is checked this densely
  double output_spacing = 0.1;     // m, the returned poses are at most this far apart
  TimingConfig timing;
};

// "rrtconnect", "rrtstar", "prmstar", "bitstar", "kpiece1".
std::vector<std::string> planner_names();

// Seeds OMPL's random generators; call once before the first planner is created.
void set_random_seed(unsigned seed);

struct PlannedPath {
  std::vector<Pose2D> poses;     // start to goal; yaw along the motion for SE(2)
  TimedPath timed;               // poses with the velocity profile
  double length_m = 0.0;         // arc length of the positions
  double raw_length_m = 0.0;     // before simplification
  double planning_time_s = 0.0;  // search + simplification
  std::string planner;           // the canonical planner name
};

class PathPlanner {
 public:
  // Checks the config (planner name, parameters, positive sizes) against the map.
  static Result<PathPlanner> create(std::shared_ptr<const MapGeometry> map,
                                    const PlannerConfig& config = {});
  ~PathPlanner();
  PathPlanner(PathPlanner&&) noexcept;
  PathPlanner& operator=(PathPlanner&&) noexcept;
  PathPlanner(const PathPlanner&) = delete;
  PathPlanner& operator=(const PathPlanner&) = delete;

  // Plans from start to goal avoiding the map and the extra discs (other robots).
  Result<PlannedPath> plan(const Pose2D& start, const Pose2D& goal,
                           const std::vector<DiscObstacle>& extra = {}) const;

  const PlannerConfig& config() const;
  const MapGeometry& map() const;

 private:
  struct Impl;
  explicit PathPlanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace digfleet::planner
