#pragma once
// Gesture scripts: the scenario's steps (absolute times or pauses) become per-person gesture cues
// for the world, timed by the generator's gesture durations; a generated script is a random
// command of 3 to 5 gestures that the grammar accepts exactly at its last gesture. Pure functions.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/core/rng.hpp"
#include "digfleet/interpreter/matcher.hpp"
#include "digfleet/scenarios/scenario.hpp"
#include "digfleet/sim2d/world.hpp"

namespace digfleet::scenarios {

// How long the world's performer takes for one gesture from its cue: the arm rises, performs,
// lowers (synth::gesture_timing with the default style, which sim2d's cameras draw) (s).
double gesture_duration_s(int gesture);

struct TimedGesture {
  std::string person;
  int gesture = 12;
  double start_s = 0.0;  // s, the cue
  double end_s = 0.0;    // s, the arm is back at rest
};

struct ResolvedScript {
  std::vector<TimedGesture> gestures;                          // in time order
  std::map<std::string, std::vector<sim2d::GestureCue>> cues;  // per person: gesture, then null
  std::vector<int> expected_tokens;                            // default expectation: script order
  std::vector<ExpectedCommand> generated_commands;             // a generated script's command
  double end_s = 0.0;                                          // s, the last gesture's end
};

// A random gesture sequence of min..max gestures accepted by the grammar exactly at its end (no
// shorter prefix fires a rule), whose rule's target is not `pointed`. Returns the gestures and
// the rule index; an error when the grammar has no such command.
struct GeneratedCommand {
  std::vector<int> gestures;
  int rule = -1;
};
Result<GeneratedCommand> generate_command(const interpreter::CompiledGrammar& grammar, Rng& rng,
                                          int min_length, int max_length);

// Steps (or the generated command, drawn from `seed`) to cues and expectations. The error names
// the step's line when steps overlap in time for one person.
Result<ResolvedScript> resolve_script(const Scenario& scenario,
                                      const interpreter::CompiledGrammar& grammar,
                                      std::uint64_t seed);

}  // namespace digfleet::scenarios
