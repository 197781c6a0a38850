#include "digfleet/scenarios/script.hpp"

#include <algorithm>
#include <numeric>

#include "digfleet/synth/motion.hpp"

namespace digfleet::scenarios {

double gesture_duration_s(int gesture) {
  const auto g = synth::gesture_from_id(gesture);
  if (!g || *g == synth::Gesture::kNull) return 0.0;
  return synth::gesture_timing(*g, synth::GestureStyle{}).lower_end_s;
}

namespace {

// Depth-first search in a random order for a path of exactly `remaining` more gestures from
// `state` that ends in an accepting state of an allowed rule and passes through no other
// accepting state (the matcher fires at the shortest match).
bool extend(const interpreter::CompiledGrammar& grammar, Rng& rng, int state, int remaining,
            std::vector<int>& out, int& rule) {
  std::vector<int> next = grammar.next_gestures(state);
  for (std::size_t i = next.size(); i > 1; --i) {  // Fisher-Yates with the deterministic Rng
    std::swap(next[i - 1],
              next[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(i) - 1))]);
  }
  for (const int g : next) {
    if (g == interpreter::kNullGesture) continue;
    const int to = grammar.step(state, g);
    if (to == interpreter::CompiledGrammar::kDead) continue;
    const int accepting = grammar.accepting_rule(to);
    out.push_back(g);
    if (remaining == 1) {
      if (accepting >= 0 &&
          grammar.grammar().rules[static_cast<std::size_t>(accepting)].target.kind !=
              interpreter::TargetKind::kPointed) {
        rule = accepting;
        return true;
      }
    } else if (accepting < 0 && extend(grammar, rng, to, remaining - 1, out, rule)) {
      return true;
    }
    out.pop_back();
  }
  return false;
}

}  // namespace

Result<GeneratedCommand> generate_command(const interpreter::CompiledGrammar& grammar, Rng& rng,
                                          int min_length, int max_length) {
  std::vector<int> lengths(static_cast<std::size_t>(std::max(0, max_length - min_length + 1)));
  std::iota(lengths.begin(), lengths.end(), min_length);
  // The first length tried is drawn uniformly; the others follow if it has no command.
  if (!lengths.empty()) {
    std::rotate(lengths.begin(),
                lengths.begin() + rng.uniform_int(0, static_cast<int>(lengths.size()) - 1),
                lengths.end());
  }
  for (const int length : lengths) {
    GeneratedCommand out;
    if (length > 0 && extend(grammar, rng, grammar.start(), length, out.gestures, out.rule))
      return out;
  }
  return Error{"grammar '" + grammar.grammar().name + "' has no command of " +
               std::to_string(min_length) + " to " + std::to_string(max_length) + " gestures"};
}

Result<ResolvedScript> resolve_script(const Scenario& scenario,
                                      const interpreter::CompiledGrammar& grammar,
                                      std::uint64_t seed) {
  std::vector<ScriptStep> steps = scenario.script;
  ResolvedScript out;
  if (scenario.generated) {
    const GeneratedScript& gen = *scenario.generated;
    Rng rng(derive_seed(seed, 0x5C819));
    Result<GeneratedCommand> command =
        generate_command(grammar, rng, gen.min_length, gen.max_length);
    if (!command)
      return Error{scenario.file.string() + ": script.generate: " + command.error().message};
    steps.clear();
    for (std::size_t i = 0; i < command->gestures.size(); ++i) {
      ScriptStep step;
      step.person = gen.person;
      step.gesture = command->gestures[i];
      if (i == 0) step.at_s = gen.start_s;
      step.pause_s = gen.pause_s;
      steps.push_back(step);
    }
    out.generated_commands.push_back(
        {grammar.grammar().rules[static_cast<std::size_t>(command->rule)].action, ""});
  }
  std::map<std::string, double> person_end;  // s, each person's last gesture end
  double previous_end = 0.0;
  for (const ScriptStep& step : steps) {
    const double start = step.at_s ? *step.at_s : previous_end + step.pause_s;
    const auto busy = person_end.find(step.person);
    if (busy != person_end.end() && start < busy->second - 1e-9) {
      return Error{scenario.file.string() + ":" + std::to_string(step.line) +
                   ": script: gesture '" + std::string(interpreter::gesture_name(step.gesture)) +
                   "' of person '" + step.person + "' starts at " + std::to_string(start) +
                   " s, before the previous one ends at " + std::to_string(busy->second) + " s"};
    }
    TimedGesture g{step.person, step.gesture, start, start + gesture_duration_s(step.gesture)};
    if (step.gesture == interpreter::kNullGesture) g.end_s = start;
    person_end[step.person] = g.end_s;
    previous_end = g.end_s;
    out.gestures.push_back(g);
  }
  std::stable_sort(
      out.gestures.begin(), out.gestures.end(),
      [](const TimedGesture& a, const TimedGesture& b) { return a.start_s < b.start_s; });
  for (const TimedGesture& g : out.gestures) {
    auto& cues = out.cues[g.person];
    const auto id = synth::gesture_from_id(g.gesture);
    cues.push_back({g.start_s, id.value_or(synth::Gesture::kNull)});
    if (g.end_s > g.start_s) cues.push_back({g.end_s, synth::Gesture::kNull});
    out.end_s = std::max(out.end_s, g.end_s);
  }
  // Expected tokens: person by person (in the scenario's order of people), each in time order.
  for (const PersonSpec& person : scenario.people) {
    for (const TimedGesture& g : out.gestures) {
      if (g.person == person.name && g.gesture != interpreter::kNullGesture) {
        out.expected_tokens.push_back(g.gesture);
      }
    }
  }
  return out;
}

}  // namespace digfleet::scenarios
