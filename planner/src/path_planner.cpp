#include "digfleet/planner/path_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "digfleet/planner/goals.hpp"

namespace digfleet::planner {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kTurnInPlace = 0.5;  // rad: a sharper corner is a stop and a turn in place

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool optimizing(const std::string& name) {
  return name == "rrtstar" || name == "prmstar" || name == "bitstar";
}

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "rrtconnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "rrtstar") return std::make_shared<og::RRTstar>(si);
  if (name == "prmstar") return std::make_shared<og::PRMstar>(si);
  if (name == "bitstar") return std::make_shared<og::BITstar>(si);
  if (name == "kpiece1") return std::make_shared<og::KPIECE1>(si);
  return nullptr;
}

Vec2 xy(const ob::State* s) {
  const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  return {se2->getX(), se2->getY()};
}

// SE(2) motions are straight in the plane: the disc sweep is checked exactly by sphere tracing.
class SweptDiscValidator : public ob::MotionValidator {
 public:
  SweptDiscValidator(const ob::SpaceInformationPtr& si, const MapGeometry& map, double radius,
                     const std::vector<DiscObstacle>& extra)
      : ob::MotionValidator(si), map_(map), radius_(radius), extra_(extra) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const bool ok = map_.segment_free(xy(s1), xy(s2), radius_, extra_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    // Bisection-free answer: march at the check resolution and report the last free state.
    const Vec2 a = xy(s1);
    const Vec2 b = xy(s2);
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    const int steps = std::max(1, static_cast<int>(std::ceil(length / 0.02)));
    for (int k = 1; k <= steps; ++k) {
      const double u = static_cast<double>(k) / steps;
      const Vec2 p{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)};
      if (!map_.is_free(p, radius_, extra_)) {
        const double prev = static_cast<double>(k - 1) / steps;
        if (last_valid.first != nullptr)
          si_->getStateSpace()->interpolate(s1, s2, prev, last_valid.first);
        last_valid.second = prev;
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const MapGeometry& map_;
  double radius_;
  const std::vector<DiscObstacle>& extra_;
};

std::string fmt_point(const Pose2D& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x, p.y);
  return buf;
}

// Greedy string pulling: from each kept vertex, jump to the farthest later vertex in straight
// sight (the disc sweeps the segment freely). The input is dense, so the result is taut within
// the raw path's homotopy class. Each jump scans backwards from the end: O(n) sweeps per vertex.
std::vector<Vec2> pull_string(const std::vector<Vec2>& pts, const MapGeometry& map, double r,
                              const std::vector<DiscObstacle>& extra) {
  if (pts.size() < 3) return pts;
  std::vector<Vec2> out{pts.front()};
  size_t i = 0;
  while (i + 1 < pts.size()) {
    size_t j = pts.size() - 1;
    while (j > i + 1 && !map.segment_free(pts[i], pts[j], r, extra)) --j;
    out.push_back(pts[j]);
    i = j;
  }
  return out;
}

// Points at most `spacing` apart along the polyline.
std::vector<Vec2> densify(const std::vector<Vec2>& vertices, double spacing) {
  std::vector<Vec2> pts;
  for (const Vec2& v : vertices) {
    if (!pts.empty() && std::hypot(v.x - pts.back().x, v.y - pts.back().y) < 1e-6) continue;
    if (!pts.empty()) {
      const Vec2 a = pts.back();
      const double len = std::hypot(v.x - a.x, v.y - a.y);
      const int n = static_cast<int>(std::ceil(len / spacing));
      for (int k = 1; k < n; ++k) {
        const double u = static_cast<double>(k) / n;
        pts.push_back({a.x + u * (v.x - a.x), a.y + u * (v.y - a.y)});
      }
    }
    pts.push_back(v);
  }
  return pts;
}

// SE(2) output: positions every `spacing` metres, yaw along the motion, turns in place at the
// ends and at corners sharper than kTurnInPlace.
std::vector<Pose2D> se2_poses(const std::vector<Vec2>& vertices, const Pose2D& start,
                              const Pose2D& goal, double spacing) {
  const std::vector<Vec2> pts = densify(vertices, spacing);
  std::vector<Pose2D> out{start};
  if (pts.size() < 2) {
    out.push_back({start.x, start.y, goal.yaw});
    return out;
  }
  std::vector<double> heading(pts.size() - 1);
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    heading[k] = std::atan2(pts[k + 1].y - pts[k].y, pts[k + 1].x - pts[k].x);
  }
  auto turn_to = [&out](Vec2 p, double yaw) {
    if (std::abs(wrap_angle(yaw - out.back().yaw)) > 1e-3) out.push_back({p.x, p.y, yaw});
  };
  turn_to(pts[0], heading[0]);
  for (size_t k = 1; k + 1 < pts.size(); ++k) {
    const double bend = wrap_angle(heading[k] - heading[k - 1]);
    if (std::abs(bend) > kTurnInPlace) {
      out.push_back({pts[k].x, pts[k].y, heading[k - 1]});
      out.push_back({pts[k].x, pts[k].y, heading[k]});
    } else {
      out.push_back({pts[k].x, pts[k].y, wrap_angle(heading[k - 1] + 0.5 * bend)});
    }
  }
  out.push_back({pts.back().x, pts.back().y, heading.back()});
  turn_to(pts.back(), goal.yaw);
  return out;
}

}  // namespace

std::vector<std::string> planner_names() {
  return {"rrtconnect", "rrtstar", "prmstar", "bitstar", "kpiece1"};
}

void set_random_seed(unsigned seed) {
  ompl::RNG::setSeed(seed);
}

struct PathPlanner::Impl {
  std::shared_ptr<const MapGeometry> map;
  PlannerConfig config;
};

PathPlanner::PathPlanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PathPlanner::~PathPlanner() = default;
PathPlanner::PathPlanner(PathPlanner&&) noexcept = default;
PathPlanner& PathPlanner::operator=(PathPlanner&&) noexcept = default;
const PlannerConfig& PathPlanner::config() const {
  return impl_->config;
}
const MapGeometry& PathPlanner::map() const {
  return *impl_->map;
}

Result<PathPlanner> PathPlanner::create(std::shared_ptr<const MapGeometry> map,
                                        const PlannerConfig& config) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  if (!map) return Error{"planner: no map"};
  PlannerConfig c = config;
  c.planner = lower(c.planner);
  if (c.footprint_radius <= 0.0 || c.time_budget_s <= 0.0 || c.check_resolution <= 0.0 ||
      c.output_spacing <= 0.0 || c.optimize_time_s < 0.0 || c.attempts < 1 ||
      c.simplify_time_s < 0.0 ||
      (c.space == StateSpaceKind::kReedsShepp && c.turning_radius <= 0.0)) {
    return Error{
        "planner config: footprint_radius, time_budget_s, check_resolution, "
        "output_spacing and turning_radius must be positive"};
  }
  if (c.timing.max_speed <= 0.0 || c.timing.max_accel <= 0.0 || c.timing.max_angular_speed <= 0.0 ||
      c.timing.max_angular_accel <= 0.0 || c.timing.max_lateral_accel <= 0.0) {
    return Error{"planner config: timing limits must be positive"};
  }
  // Instantiate the planner once on a throwaway space to check its name and parameters.
  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, 0.0);
  bounds.setHigh(0, 1.0);
  bounds.setLow(1, 0.0);
  bounds.setHigh(1, 1.0);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const ob::PlannerPtr probe = make_planner(c.planner, si);
  if (!probe) {
    return Error{"unknown planner '" + config.planner +
                 "' (expected rrtconnect, rrtstar, prmstar, bitstar or kpiece1)"};
  }
  for (const auto& [key, value] : c.params) {
    if (!probe->params().hasParam(key)) {
      return Error{"unknown parameter '" + key + "' for planner '" + c.planner + "'"};
    }
    if (!probe->params().setParam(key, value)) {
      return Error{"planner '" + c.planner + "': bad value '" + value + "' for parameter '" + key +
                   "'"};
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->map = std::move(map);
  impl->config = std::move(c);
  return PathPlanner(std::move(impl));
}

Result<PlannedPath> PathPlanner::plan(const Pose2D& start, const Pose2D& goal,
                                      const std::vector<DiscObstacle>& extra) const {
  const auto t0 = std::chrono::steady_clock::now();
  const PlannerConfig& c = impl_->config;
  const MapGeometry& map = *impl_->map;
  const double r = c.footprint_radius;
  if (!map.is_free({start.x, start.y}, r, extra)) {
    return Error{"start in collision: " + fmt_point(start) + " has clearance " +
                 std::to_string(map.clearance({start.x, start.y})) + " m, the footprint needs " +
                 std::to_string(r) + " m (or another robot is there)"};
  }
  if (!map.is_free({goal.x, goal.y}, r, extra)) {
    return Error{"goal in collision: " + fmt_point(goal) + " has clearance " +
                 std::to_string(map.clearance({goal.x, goal.y})) + " m, the footprint needs " +
                 std::to_string(r) + " m (or another robot is there)"};
  }
  if (!map.connected({start.x, start.y}, {goal.x, goal.y}, r, extra)) {
    return Error{"goal unreachable: no free passage for a footprint of radius " +
                 std::to_string(r) + " m from " + fmt_point(start) + " to " + fmt_point(goal)};
  }
  auto finish = [&](std::vector<Pose2D> poses, double raw_length) {
    PlannedPath out;
    out.poses = std::move(poses);
    out.timed = time_path(out.poses, c.timing);
    out.length_m = path_length(out.poses);
    out.raw_length_m = raw_length;
    out.planner = c.planner;
    out.planning_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const bool same_place = std::hypot(goal.x - start.x, goal.y - start.y) < 1e-6;
  if (same_place || map.segment_free({start.x, start.y}, {goal.x, goal.y}, r, extra)) {
    if (c.space == StateSpaceKind::kSE2 || same_place) {
      // A straight line is optimal; no search needed (turns in place at the ends).
      const std::vector<Vec2> line{{start.x, start.y}, {goal.x, goal.y}};
      return finish(se2_poses(line, start, goal, c.output_spacing), path_length({start, goal}));
    }
  }

  // The OMPL objects live for this query only: the validity checker refers to `extra`.
  ob::StateSpacePtr space;
  if (c.space == StateSpaceKind::kReedsShepp) {
    space = std::make_shared<ob::ReedsSheppStateSpace>(c.turning_radius);
  } else {
    space = std::make_shared<ob::SE2StateSpace>();
  }
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, map.min_corner().x);
  bounds.setHigh(0, map.max_corner().x);
  bounds.setLow(1, map.min_corner().y);
  bounds.setHigh(1, map.max_corner().y);
  space->as<ob::SE2StateSpace>()->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&map, r, &extra](const ob::State* s) { return map.is_free(xy(s), r, extra); });
  if (c.space == StateSpaceKind::kSE2) {
    si->setMotionValidator(std::make_shared<SweptDiscValidator>(si, map, r, extra));
  }
  si->setStateValidityCheckingResolution(
      std::min(0.5, c.check_resolution / std::max(1e-9, space->getMaximumExtent())));
  si->setup();

  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  s->setXY(start.x, start.y);
  s->setYaw(start.yaw);
  g->setXY(goal.x, goal.y);
  g->setYaw(goal.yaw);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  const bool refine = optimizing(c.planner) && c.optimize_time_s > 0.0;
  if (!refine) objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  pdef->setOptimizationObjective(objective);

  auto positions = [](og::PathGeometric& p) {
    std::vector<Pose2D> poses;
    for (const ob::State* st : p.getStates()) {
      const auto* se2 = st->as<ob::SE2StateSpace::StateType>();
      poses.push_back({se2->getX(), se2->getY(), se2->getYaw()});
    }
    return poses;
  };
  const int attempts = c.space == StateSpaceKind::kSE2 ? c.attempts : 1;
  std::vector<Vec2> best;
  double best_length = std::numeric_limits<double>::infinity();
  double best_raw = 0.0;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const double left =
        c.time_budget_s -
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (left <= 0.0) break;
    pdef->clearSolutionPaths();
    const ob::PlannerPtr planner = make_planner(c.planner, si);
    planner->params().setParams(c.params);
    planner->setProblemDefinition(pdef);
    planner->setup();
    if (refine) objective->setCostThreshold(ob::Cost(0.0));
    const double first = refine ? std::min(c.optimize_time_s, left) : left;
    ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(first));
    if (refine && status != ob::PlannerStatus::EXACT_SOLUTION && left > first) {
      // Nothing yet after the refinement time: take the first solution within the budget.
      objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
      status = planner->solve(ob::timedPlannerTerminationCondition(left - first));
    }
    if (status != ob::PlannerStatus::EXACT_SOLUTION) continue;
    auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    const double raw_length = path_length(positions(path));
    if (c.simplify) {
      og::PathSimplifier simplifier(si);
      simplifier.simplify(path, c.simplify_time_s);
    }
    if (c.space == StateSpaceKind::kReedsShepp) {
      // Dense along the Reeds-Shepp curves; the yaw comes from the states.
      const double length = path.length();
      path.interpolate(static_cast<unsigned>(std::ceil(length / c.output_spacing)) + 1);
      std::vector<Pose2D> poses = positions(path);
      poses.front() = start;
      poses.back() = goal;
      return finish(std::move(poses), raw_length);
    }
    std::vector<Vec2> vertices;
    for (const Pose2D& p : positions(path)) vertices.push_back({p.x, p.y});
    if (c.simplify) vertices = pull_string(densify(vertices, 0.25), map, r, extra);
    std::vector<Pose2D> as_poses;
    for (const Vec2& v : vertices) as_poses.push_back({v.x, v.y, 0.0});
    const double length = path_length(as_poses);
    if (length < best_length) {
      best_length = length;
      best = std::move(vertices);
      best_raw = raw_length;
    }
  }
  if (best.empty()) {
    return Error{"time budget exhausted: " + c.planner + " found no path from " + fmt_point(start) +
                 " to " + fmt_point(goal) + " in " + std::to_string(c.time_budget_s) + " s"};
  }
  return finish(se2_poses(best, start, goal, c.output_spacing), best_raw);
}

}  // namespace digfleet::planner
