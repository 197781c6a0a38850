#pragma once
// What a run is judged by, as pure functions: the edit-distance alignment of recognized tokens to
// the expected ones (token accuracy = (N - S - D - I) / N, floored at 0, as word accuracy), the
// paper's sequence criterion (a sequence counts only if every gesture in it is recognized, in
// order, with nothing extra), in-order matching of commands, the outcome checks of a scenario,
// and the batch aggregation of many runs by distance band and condition.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "digfleet/core/map.hpp"
#include "digfleet/scenarios/scenario.hpp"

namespace digfleet::scenarios {

struct TokenAlignment {
  int matches = 0;
  int substitutions = 0;
  int deletions = 0;   // expected, not recognized
  int insertions = 0;  // recognized, not expected
  // Aligned pairs (expected, recognized); -1 marks a gap. Substitutions give confusions.
  std::vector<std::pair<int, int>> pairs;
  int errors() const { return substitutions + deletions + insertions; }
};

// Levenshtein alignment with unit costs; ties prefer match/substitution, then deletion.
TokenAlignment align_tokens(const std::vector<int>& expected, const std::vector<int>& recognized);
// (N - errors) / N floored at 0; with N = 0: 1 without insertions, else 0.
double token_accuracy(const TokenAlignment& alignment);
// The matched pairs of an alignment as indices (into expected, into recognized), in order: where
// the same gesture was signed and recognized, to time the one against the other.
std::vector<std::pair<std::size_t, std::size_t>> matched_indices(const TokenAlignment& alignment);
bool sequence_correct(const std::vector<int>& expected, const std::vector<int>& recognized);

struct IssuedCommand {
  double time_s = 0.0;
  std::string action;
  std::string rule;
  std::string target;               // the interpreter's target ("nearest", "all", a name)
  std::vector<std::string> robots;  // who the fleet addressed ([] when rejected)
  std::string user;
};

struct CommandMatch {
  int expected = 0;
  int matched = 0;         // expected commands issued, in order
  int false_commands = 0;  // issued commands that match no expected one
};
// Greedy in-order matching: an issued command matches the next expected one when the action is
// the same and the expected robot is "" or among the robots it addressed.
CommandMatch match_commands(const std::vector<ExpectedCommand>& expected,
                            const std::vector<IssuedCommand>& issued);

struct FinalRobot {
  std::string name;
  Pose2D pose;
  std::string status;  // idle | moving | reached | stopped | failed
};

// Everything the outcome checks look at.
struct RunFacts {
  std::vector<int> expected_tokens;
  std::vector<int> recognized_tokens;
  std::vector<ExpectedCommand> expected_commands;  // resolved (scenario's or generated)
  bool check_commands = false;
  std::vector<IssuedCommand> commands;
  std::vector<FinalRobot> robots;
  int collisions = 0;
  double sim_time_s = 0.0;
};

// The failed checks, each a sentence naming what and by how much; empty means success.
std::vector<std::string> check_outcome(const ExpectedOutcome& expect, const RunFacts& facts);

// One run as the batch sees it (the JSON of `digfleet run` carries these fields).
struct RunSummary {
  std::string scenario;
  std::uint64_t seed = 1;
  std::vector<int> expected_tokens;
  std::vector<int> recognized_tokens;
  bool sequence_correct = false;
  int expected_commands = 0;
  int matched_commands = 0;
  int false_commands = 0;
  int collisions = 0;
  double sim_time_s = 0.0;
  std::optional<double> completion_time_s;  // s, when the last expected command was issued
  double null_time_s = 0.0;  // s of the run with no scripted gesture (false-command exposure)
  double distance_m = 0.0;   // m, user to the nearest robot at the first gesture
  std::string condition;     // "environment/lighting/clutter/degradation"
  bool success = false;
  double wall_time_s = 0.0;  // s of wall clock (not part of the golden result)
};

struct BandStats {
  double min_m = 0.0, max_m = 0.0;
  int sequences = 0;
  double sequence_accuracy = 0.0;
  double token_accuracy = 0.0;
};
struct ConditionStats {
  std::string condition;
  int sequences = 0;
  double sequence_accuracy = 0.0;
  double token_accuracy = 0.0;
};

struct Evaluation {
  int runs = 0;
  int sequences = 0;  // runs with at least one expected token
  double sequence_accuracy = 0.0;
  double token_accuracy = 0.0;        // sum max(0, N - errors) / sum N
  double command_success_rate = 0.0;  // matched / expected commands (1 when none expected)
  int false_commands = 0;
  double false_commands_per_hour = 0.0;  // per hour of null (no scripted gesture) time
  int collisions = 0;
  double mean_completion_time_s = 0.0;  // over runs with every expected command issued
  int successes = 0;
  std::vector<BandStats> by_distance;
  std::vector<ConditionStats> by_condition;
  std::vector<std::vector<int>> confusion;  // 13 x 13 expected x recognized over aligned pairs
  // The token errors over every run's alignment, and by class: a recognized token that matches
  // nothing (insertion) is counted under its own class, an expected one that was missed
  // (deletion) under the expected class.
  int substitutions = 0, deletions = 0, insertions = 0;
  std::vector<int> insertions_by_class;  // 13
  std::vector<int> deletions_by_class;   // 13
  double wall_time_per_sim_minute_s = 0.0;
};

// Bands are [edges[i], edges[i+1]); runs outside every band are left out of by_distance.
Evaluation evaluate_runs(const std::vector<RunSummary>& runs,
                         const std::vector<double>& band_edges_m = {0, 10, 20, 30, 40, 50});

}  // namespace digfleet::scenarios
