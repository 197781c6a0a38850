#pragma once
// What the interpreter emits: typed robot commands and feedback events a robot can show the user.

#include <string>
#include <vector>

#include "digfleet/interpreter/grammar.hpp"

namespace digfleet::interpreter {

struct Command {
  std::string action;                 // "approach", "stop", "cancel", ...
  std::string rule;                   // the grammar rule that produced it ("" for global rules)
  Target target;                      // resolved: never kDefault
  std::vector<Parameter> parameters;  // distances (m) and speeds (m/s) already scaled by modifiers
  double scale = 1.0;                 // the product of the modifiers in the command
  std::vector<int> gestures;          // the tokens that made it, in order
  double time_s = 0.0;                // end of the last token
  double confidence = 0.0;            // the lowest token confidence
  const Parameter* find(const std::string& name) const;
};

struct FeedbackEvent {
  enum class Kind {
    kPending,                 // a partial match; more tokens expected
    kWaitingForConfirmation,  // only the confirm gesture can complete the command
    kConfirmed,               // a command was emitted
    kNotUnderstood,           // the tokens match no rule
    kCancelled,               // the cancel gesture discarded the pending command or the task
    kTimedOut,                // too long between tokens; the partial command was discarded
    kStopped,                 // stop pre-empted everything
  } kind = Kind::kPending;
  double time_s = 0.0;
  std::string message;  // for the user: "waiting for confirmation", "not understood", ...
};
std::string_view event_kind_name(FeedbackEvent::Kind kind);  // "pending", "waiting-for-confirmation", ...

}  // namespace digfleet::interpreter
