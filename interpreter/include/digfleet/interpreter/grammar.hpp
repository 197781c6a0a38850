#pragma once
// The gesture-grammar language. A grammar file defines commands as patterns over gesture tokens:
//
//   # comments run to the end of the line
//   grammar assistive
//   option timeout = 6 s                 # between tokens; a half-finished sequence is discarded
//   option confirm = thumbs-up           # "waiting for confirmation" when only this can follow
//   option cancel = thumbs-down          # cancels the pending command or the running task
//   option stop = stop                   # pre-empts everything, clears pending input (default;
//                                        # it may name another gesture but never be 'none')
//   option stop_target = all
//   option default_target = nearest      # nearest | all | pointed | a robot name
//   modifier go-up = 2.0                 # each go-up in a command doubles its distances/speeds
//   come = beckoning (go-up | go-down)* thumbs-up -> approach(distance = 1.0 m)
//   that = pointing beckoning thumbs-up -> approach(distance = 1.0 m) to pointed
//
// Patterns: sequences of gesture names, ( a | b ) alternatives, and the postfix operators
// * (any number), + (one or more), ? (optional). Parameters: numbers with a unit (m, s, deg,
// m/s, x) or a bare number, words, or "strings". One statement per line (a parenthesis may span
// lines). Errors name file:line:column.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"

namespace digfleet::interpreter {

struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const { return file + ":" + std::to_string(line) + ":" + std::to_string(column); }
};

struct PatternNode {
  enum class Kind { kGesture, kSequence, kAlternatives, kRepeat } kind = Kind::kSequence;
  int gesture = -1;                   // kGesture
  std::vector<PatternNode> children;  // kSequence, kAlternatives; kRepeat has one
  int min_count = 0;                  // kRepeat: 0 for * and ?, 1 for +
  bool unbounded = true;              // kRepeat: false for ?
  SourceLocation where;
};

struct ParameterValue {
  bool is_number = false;
  double number = 0.0;
  std::string unit;  // "", "m", "s", "deg", "m/s", "x"
  std::string text;  // words and strings
};

struct Parameter {
  std::string name;
  ParameterValue value;
};

enum class TargetKind { kDefault, kNearest, kAll, kPointed, kNamed };
struct Target {
  TargetKind kind = TargetKind::kDefault;
  std::string name;  // kNamed
};
std::string target_string(const Target& target);  // "nearest", "all", "pointed", the name

struct Rule {
  std::string name;
  PatternNode pattern;
  std::string action;
  std::vector<Parameter> parameters;
  Target target;
  SourceLocation where;
};

struct Grammar {
  std::string name;
  std::string file;
  double timeout_s = 6.0;
  // Gesture ids. Stop and cancel are on by default (safety first); stop cannot be disabled.
  std::optional<int> confirm;
  std::optional<int> cancel = 10;  // thumbs-down
  std::optional<int> stop = 11;    // stop
  Target stop_target{TargetKind::kAll, {}};
  Target default_target{TargetKind::kNearest, {}};
  std::map<int, double> modifiers;  // gesture id -> factor on distances and speeds
  std::vector<Rule> rules;
};

// Parses the text of a grammar (syntax and names only; compile() checks the rules as a whole).
Result<Grammar> parse_grammar(const std::string& text, const std::string& file);
Result<Grammar> load_grammar(const std::filesystem::path& path);

}  // namespace digfleet::interpreter
