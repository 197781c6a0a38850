#pragma once
// The grammar compiled to a deterministic automaton over gesture tokens, and the matcher that runs
// it one token at a time. A rule fires as soon as its pattern is complete (the shortest match),
// so compile() rejects grammars with rules that can never fire or that accept the same sequence.

#include <array>
#include <memory>
#include <vector>

#include "digfleet/core/result.hpp"
#include "digfleet/interpreter/command.hpp"
#include "digfleet/interpreter/token.hpp"

namespace digfleet::interpreter {

class CompiledGrammar {
 public:
  // Checks the rules as a whole: the empty sequence, rules using the global stop or cancel
  // gestures, rules that accept the same sequence (ambiguous), rules that can never fire
  // (unreachable). Errors name file:line:column of the rule at fault.
  static Result<std::shared_ptr<const CompiledGrammar>> compile(Grammar grammar);

  static constexpr int kDead = -1;
  const Grammar& grammar() const { return grammar_; }
  int start() const { return 0; }
  int step(int state, int gesture) const;
  int accepting_rule(int state) const { return accept_[static_cast<std::size_t>(state)]; }  // -1: none
  std::vector<int> next_gestures(int state) const;  // gestures with a live transition
  std::size_t state_count() const { return transitions_.size(); }

 private:
  CompiledGrammar() = default;
  Grammar grammar_;
  std::vector<std::array<int, kGestureCount>> transitions_;
  std::vector<int> accept_;
};

// Loads, parses and compiles a grammar file.
Result<std::shared_ptr<const CompiledGrammar>> load_compiled_grammar(const std::filesystem::path& path);

class Matcher {
 public:
  enum class State { kIdle, kPending, kConfirmed };
  struct Output {
    std::vector<Command> commands;
    std::vector<FeedbackEvent> events;
  };

  explicit Matcher(std::shared_ptr<const CompiledGrammar> grammar);

  // Consumes one token (times must not decrease).
  Output push(const GestureToken& token);
  // Advances the clock without a token: a half-finished sequence older than the timeout is
  // discarded.
  Output tick(double now_s);

  State state() const { return state_; }
  const std::vector<int>& partial() const { return partial_; }  // gestures of the pending match

 private:
  void clear();
  Command make_command(int rule, double time_s) const;
  Target resolve(const Target& target) const;

  std::shared_ptr<const CompiledGrammar> grammar_;
  State state_ = State::kIdle;
  int dfa_state_ = 0;
  std::vector<int> partial_;
  double last_token_s_ = 0;
  double min_confidence_ = 1.0;
};

}  // namespace digfleet::interpreter
