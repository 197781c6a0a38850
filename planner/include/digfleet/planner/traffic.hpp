#pragma once
// Space-time deconfliction, after Open-RMF's traffic schedule: the schedule holds every robot's
// timed path on one clock; a new path is checked against all of them with the footprints swept
// along both paths; a conflict is resolved by making the newcomer wait at its start (the lowest
// priority yields), and the answer says who waits for whom and how long.
//
// A robot occupies its first pose before its path starts and its last pose after it ends (it is
// parked there), so a path through a parked robot conflicts for good and cannot be fixed by
// waiting: plan around parked robots (plan_fleet passes them to the planner as discs).

#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/path.hpp"
#include "digfleet/core/result.hpp"

namespace digfleet::planner {

struct ScheduleConfig {
  double time_step_s = 0.05;   // s, the paths are compared at this interval
  double safety_margin = 0.1;  // m, required gap between footprints beyond touching
  double wait_step_s = 0.25;   // s, waits are tried in these increments
  double max_wait_s = 120.0;   // s, the longest wait tried before giving up
};

struct ScheduledPath {
  TimedPath path;                 // robot_id names the robot; times relative to start_time_s
  double footprint_radius = 0.3;  // m
  double start_time_s = 0.0;      // s on the schedule's clock when the path begins
};

struct Conflict {
  std::string robot_a;
  std::string robot_b;
  double time_s = 0.0;  // s on the schedule's clock, the first sample in conflict
  Vec2 where_a;         // m, the robots' positions then
  Vec2 where_b;
  double distance = 0.0;  // m, between the centres
};

struct Wait {
  std::string robot_id;                // who waits
  std::vector<std::string> waits_for;  // whom it yields to, in the order the conflicts arose
  Pose2D at;                           // where it waits (its start)
  double start_time_s = 0.0;           // s on the schedule's clock
  double duration_s = 0.0;             // s
};

// The first time at which the two footprints come closer than their radii plus the margin,
// sampled every time_step_s and padded by the distance both can travel in half a step (so the
// check holds between samples too). Pure.
std::optional<Conflict> find_conflict(const ScheduledPath& a, const ScheduledPath& b,
                                      const ScheduleConfig& config = {});

// The path with a wait of `wait_s` at its first pose: every time shifts by wait_s. Pure.
TimedPath delay_start(const TimedPath& path, double wait_s);

class TrafficSchedule {
 public:
  explicit TrafficSchedule(ScheduleConfig config = {});

  // The earliest conflict of the candidate with any held path (other robots only).
  std::optional<Conflict> first_conflict(const ScheduledPath& candidate) const;

  struct Negotiation {
    ScheduledPath accepted;    // the candidate as held now (delayed when it waits)
    std::optional<Wait> wait;  // present when it had to wait
  };
  // Finds the shortest wait at the start (in wait_step_s steps up to max_wait_s) that clears
  // every conflict and holds the result. Error: "conflict unresolved: ..." naming both robots.
  Result<Negotiation> negotiate(const ScheduledPath& candidate);

  // Holds the path without checking; replaces the robot's previous path.
  void put(const ScheduledPath& path);
  bool remove(const std::string& robot_id);
  const std::vector<ScheduledPath>& entries() const { return entries_; }
  const ScheduleConfig& config() const { return config_; }

  struct Samples {
    std::string robot_id;
    double radius = 0.0;     // m
    double max_speed = 0.0;  // m/s
    int offset = 0;          // samples before the path starts
    std::vector<Vec2> pos;   // m, at k * time_step_s from the path's start
    Vec2 lo, hi;             // m, bounding box of pos
  };

 private:
  std::optional<Conflict> conflict_with_all(const Samples& candidate) const;

  ScheduleConfig config_;
  std::vector<ScheduledPath> entries_;
  std::vector<Samples> samples_;  // parallel to entries_
};

}  // namespace digfleet::planner
