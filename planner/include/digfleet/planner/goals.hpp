#pragma once
// Goal resolution: a command of the default grammar, the user's pose and the robot's pose become
// a goal pose. The rules are pure functions of the poses (resolve_goal_rule); resolve_goal then
// cuts pointing rays at the map's obstacles and moves a goal that lands in an obstacle to the
// nearest free pose, or refuses it with the reason.
//
// The action names are the interpreter's (interpreter/grammars/assistive.gram), so the fleet maps
// an interpreter Command to a GoalRequest 1:1 without this module depending on the interpreter.

#include <string>
#include <string_view>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/core/result.hpp"
#include "digfleet/planner/geometry.hpp"

namespace digfleet::planner {

enum class Action {
  kApproach,     // "approach": come to the user, stop at a stand-off distance facing them
  kBackAway,     // "back_away": move away from the user along the user-robot line
  kMoveLateral,  // "move_lateral": shift towards the user's left or right (Side)
  kTurn,         // "turn": turn in place by an angle (180 deg by default)
  kFollow,       // "follow": a goal behind the user at a following distance, moving with them
  kGoTo,         // "go_to": the pointed place: the pointing ray cut at the first obstacle
  kStop,         // "stop": hold the current pose
};

enum class Side { kLeft, kRight };

// "approach", "back_away", "move_lateral", "turn", "follow", "go_to", "stop".
std::string_view action_name(Action action);
// The inverse of action_name; also accepts "move_left"/"move_right" as kMoveLateral (use
// parse_side for the side) and "turn_around" as kTurn. The error names the unknown action.
Result<Action> parse_action(const std::string& name);
// "left" or "right".
Result<Side> parse_side(const std::string& name);
// Every action, in declaration order.
std::vector<Action> all_actions();

struct GoalRequest {
  Action action = Action::kApproach;
  Pose2D user;                  // m, m, rad: where the user stands and faces
  Pose2D robot;                 // m, m, rad: the robot's current pose
  double distance = 0.0;        // m, the command's distance; <= 0 means the rule's default
  double distance_scale = 1.0;  // go-up (x2) / go-down (x0.5) modifiers, multiplied in
  Side side = Side::kLeft;      // for kMoveLateral: the user's left or right
  double angle = 0.0;           // rad, for kTurn; 0 means the default (pi); positive turns left
  double pointing_yaw = 0.0;    // rad, for kGoTo: the pointing direction in the world frame
  double max_range = 0.0;       // m, for kGoTo; <= 0 means the default
};

struct GoalConfig {
  // m, stand-off from the user for approach: 3 m keeps the whole person, a raised hand included,
  // in a 640 x 480, 60 degree camera 1 m above the floor (the assistive grammar's come_here).
  double approach_distance = 3.0;
  double back_away_distance = 1.0;             // m, for back_away
  double lateral_distance = 1.0;               // m, for move_lateral
  double follow_distance = 1.5;                // m, behind the user for follow
  double turn_angle = 3.14159265358979323846;  // rad, for turn
  double pointing_max_range = 30.0;            // m, for go_to
  double footprint_radius = 0.3;               // m, the robot's disc footprint
  double max_goal_shift = 1.0;  // m, how far a blocked goal may be moved to free space
};

struct Goal {
  Action action = Action::kApproach;
  Pose2D pose;                   // m, m, rad: where the robot should end up
  bool moves_with_user = false;  // follow: re-resolve as the user moves
  bool moved = false;            // the rule's pose was blocked and was moved to free space
  double shift = 0.0;            // m, how far it was moved
};

// The rule alone: no map. Approach: on the user-robot line at the stand-off distance, facing the
// user. Back away: the robot's position pushed away from the user along that line, still facing
// the user. Move lateral: the robot's position shifted along the user's left (+90 deg of the
// user's yaw) or right, heading kept. Turn: same position, yaw + angle. Follow: behind the user
// along the user's heading at the following distance, facing the way the user faces. Go to: the
// point at max range along the pointing ray, facing along it. Stop: the robot's pose.
// When robot and user coincide, the user-robot line is the user's heading.
Pose2D resolve_goal_rule(const GoalRequest& request, const GoalConfig& config = {});

// The rule on a map: go_to's ray stops where the footprint first touches an obstacle; a goal
// whose footprint is blocked moves to the nearest free pose within max_goal_shift. Errors:
// "goal refused: ... inside an obstacle, no free pose within X m".
Result<Goal> resolve_goal(const GoalRequest& request, const MapGeometry& map,
                          const GoalConfig& config = {});

// Wraps an angle to (-pi, pi]. Pure.
double wrap_angle(double angle);

}  // namespace digfleet::planner
