#include "digfleet/interpreter/matcher.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

namespace digfleet::interpreter {
namespace {

constexpr std::size_t kMaxDfaStates = 20000;

// Thompson construction: an NFA over gesture ids with epsilon moves.
struct Nfa {
  struct State {
    std::vector<std::pair<int, int>> edges;  // (gesture, to)
    std::vector<int> epsilon;
    int accept_rule = -1;
  };
  std::vector<State> states;
  int add() {
    states.emplace_back();
    return static_cast<int>(states.size()) - 1;
  }
  std::pair<int, int> build(const PatternNode& node) {
    const int s = add(), e = add();
    switch (node.kind) {
      case PatternNode::Kind::kGesture: states[s].edges.push_back({node.gesture, e}); break;
      case PatternNode::Kind::kSequence: {
        int at = s;
        for (const auto& child : node.children) {
          const auto [cs, ce] = build(child);
          states[at].epsilon.push_back(cs);
          at = ce;
        }
        states[at].epsilon.push_back(e);
        break;
      }
      case PatternNode::Kind::kAlternatives:
        for (const auto& child : node.children) {
          const auto [cs, ce] = build(child);
          states[s].epsilon.push_back(cs);
          states[ce].epsilon.push_back(e);
        }
        break;
      case PatternNode::Kind::kRepeat: {
        const auto [cs, ce] = build(node.children.front());
        states[s].epsilon.push_back(cs);
        if (node.min_count == 0) states[s].epsilon.push_back(e);
        if (node.unbounded) states[ce].epsilon.push_back(cs);
        states[ce].epsilon.push_back(e);
        break;
      }
    }
    return {s, e};
  }
  std::vector<int> closure(std::vector<int> set) const {
    std::vector<int> stack = set;
    std::set<int> seen(set.begin(), set.end());
    while (!stack.empty()) {
      const int s = stack.back();
      stack.pop_back();
      for (int t : states[static_cast<std::size_t>(s)].epsilon) {
        if (seen.insert(t).second) stack.push_back(t);
      }
    }
    return {seen.begin(), seen.end()};
  }
};

void collect_gestures(const PatternNode& node, std::vector<std::pair<int, SourceLocation>>& out) {
  if (node.kind == PatternNode::Kind::kGesture) out.push_back({node.gesture, node.where});
  for (const auto& child : node.children) collect_gestures(child, out);
}

std::string sequence_text(const std::vector<int>& gestures) {
  std::string text;
  for (int g : gestures) {
    if (!text.empty()) text += ' ';
    text += gesture_name(g);
  }
  return text.empty() ? "(nothing)" : text;
}

}  // namespace

Result<std::shared_ptr<const CompiledGrammar>> CompiledGrammar::compile(Grammar grammar) {
  const auto& rules = grammar.rules;
  for (const Rule& rule : rules) {
    std::vector<std::pair<int, SourceLocation>> used;
    collect_gestures(rule.pattern, used);
    for (const auto& [g, where] : used) {
      if (grammar.stop && g == *grammar.stop) {
        return Error{where.str() + ": rule '" + rule.name + "' uses '" + std::string(gesture_name(g)) +
                     "', which the global stop rule always takes first"};
      }
      if (grammar.cancel && g == *grammar.cancel) {
        return Error{where.str() + ": rule '" + rule.name + "' uses '" + std::string(gesture_name(g)) +
                     "', which the global cancel rule always takes first"};
      }
      if (g == kNullGesture) {
        return Error{where.str() + ": rule '" + rule.name + "' uses 'null', which is never a token"};
      }
    }
  }
  Nfa nfa;
  const int nfa_start = nfa.add();
  for (std::size_t r = 0; r < rules.size(); ++r) {
    const auto [s, e] = nfa.build(rules[r].pattern);
    nfa.states[static_cast<std::size_t>(nfa_start)].epsilon.push_back(s);
    nfa.states[static_cast<std::size_t>(e)].accept_rule = static_cast<int>(r);
  }

  // Subset construction, remembering the shortest sequence that reaches each state.
  std::shared_ptr<CompiledGrammar> out(new CompiledGrammar());
  std::map<std::vector<int>, int> index;
  std::vector<std::vector<int>> sets;
  std::vector<std::vector<int>> example;  // shortest gesture sequence to each DFA state
  std::vector<std::set<int>> accepts;
  auto intern = [&](std::vector<int> set, const std::vector<int>& path) {
    auto [it, fresh] = index.emplace(set, static_cast<int>(sets.size()));
    if (fresh) {
      std::set<int> rules_here;
      for (int s : set) {
        if (nfa.states[static_cast<std::size_t>(s)].accept_rule >= 0) {
          rules_here.insert(nfa.states[static_cast<std::size_t>(s)].accept_rule);
        }
      }
      sets.push_back(std::move(set));
      example.push_back(path);
      accepts.push_back(rules_here);
      out->transitions_.emplace_back();
      out->transitions_.back().fill(kDead);
    }
    return it->second;
  };
  intern(nfa.closure({nfa_start}), {});
  for (std::size_t d = 0; d < sets.size(); ++d) {
    if (sets.size() > kMaxDfaStates) {
      return Error{grammar.file + ":1:1: the grammar is too complex (more than " + std::to_string(kMaxDfaStates) +
                   " automaton states)"};
    }
    for (int g = 0; g < kGestureCount; ++g) {
      std::vector<int> moved;
      for (int s : sets[d]) {
        for (const auto& [symbol, to] : nfa.states[static_cast<std::size_t>(s)].edges) {
          if (symbol == g) moved.push_back(to);
        }
      }
      if (moved.empty()) continue;
      std::vector<int> path = example[d];
      path.push_back(g);
      const int target = intern(nfa.closure(moved), path);
      out->transitions_[d][static_cast<std::size_t>(g)] = target;
    }
  }
  out->accept_.assign(sets.size(), -1);
  for (std::size_t d = 0; d < sets.size(); ++d) {
    if (accepts[d].empty()) continue;
    if (d == 0) {
      const Rule& rule = rules[static_cast<std::size_t>(*accepts[d].begin())];
      return Error{rule.where.str() + ": rule '" + rule.name + "' accepts the empty sequence"};
    }
    if (accepts[d].size() > 1) {
      const Rule& first = rules[static_cast<std::size_t>(*accepts[d].begin())];
      const Rule& second = rules[static_cast<std::size_t>(*std::next(accepts[d].begin()))];
      return Error{second.where.str() + ": rules '" + first.name + "' (line " + std::to_string(first.where.line) +
                   ") and '" + second.name + "' are ambiguous: both accept '" + sequence_text(example[d]) + "'"};
    }
    out->accept_[d] = *accepts[d].begin();
  }
  // Reachability under shortest-match firing: no path continues through an accepting state.
  std::vector<bool> reached(sets.size(), false), fires(rules.size(), false);
  std::deque<int> queue = {0};
  reached[0] = true;
  while (!queue.empty()) {
    const int d = queue.front();
    queue.pop_front();
    if (out->accept_[static_cast<std::size_t>(d)] >= 0) {
      fires[static_cast<std::size_t>(out->accept_[static_cast<std::size_t>(d)])] = true;
      continue;
    }
    for (int to : out->transitions_[static_cast<std::size_t>(d)]) {
      if (to != kDead && !reached[static_cast<std::size_t>(to)]) {
        reached[static_cast<std::size_t>(to)] = true;
        queue.push_back(to);
      }
    }
  }
  for (std::size_t r = 0; r < rules.size(); ++r) {
    if (fires[r]) continue;
    // Explain with the rule's shortest sequence and the rule that fires on a prefix of it.
    std::string why;
    for (std::size_t d = 0; d < sets.size(); ++d) {
      if (out->accept_[d] != static_cast<int>(r)) continue;
      int at = 0;
      for (std::size_t k = 0; k < example[d].size(); ++k) {
        at = out->transitions_[static_cast<std::size_t>(at)][static_cast<std::size_t>(example[d][k])];
        const int blocker = out->accept_[static_cast<std::size_t>(at)];
        if (blocker >= 0 && blocker != static_cast<int>(r)) {
          why = ": rule '" + rules[static_cast<std::size_t>(blocker)].name + "' fires first on '" +
                sequence_text({example[d].begin(), example[d].begin() + static_cast<long>(k) + 1}) + "'";
          break;
        }
      }
      break;
    }
    return Error{rules[r].where.str() + ": rule '" + rules[r].name + "' is unreachable" + why};
  }
  out->grammar_ = std::move(grammar);
  return std::shared_ptr<const CompiledGrammar>(std::move(out));
}

int CompiledGrammar::step(int state, int gesture) const {
  if (state < 0 || gesture < 0 || gesture >= kGestureCount) return kDead;
  return transitions_[static_cast<std::size_t>(state)][static_cast<std::size_t>(gesture)];
}

std::vector<int> CompiledGrammar::next_gestures(int state) const {
  std::vector<int> out;
  for (int g = 0; g < kGestureCount; ++g) {
    if (step(state, g) != kDead) out.push_back(g);
  }
  return out;
}

Result<std::shared_ptr<const CompiledGrammar>> load_compiled_grammar(const std::filesystem::path& path) {
  auto grammar = load_grammar(path);
  if (!grammar) return grammar.error();
  return CompiledGrammar::compile(std::move(grammar).value());
}

// ---------------------------------------------------------------------------------------------

const Parameter* Command::find(const std::string& name) const {
  for (const auto& p : parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::string_view event_kind_name(FeedbackEvent::Kind kind) {
  switch (kind) {
    case FeedbackEvent::Kind::kPending: return "pending";
    case FeedbackEvent::Kind::kWaitingForConfirmation: return "waiting-for-confirmation";
    case FeedbackEvent::Kind::kConfirmed: return "confirmed";
    case FeedbackEvent::Kind::kNotUnderstood: return "not-understood";
    case FeedbackEvent::Kind::kCancelled: return "cancelled";
    case FeedbackEvent::Kind::kTimedOut: return "timed-out";
    case FeedbackEvent::Kind::kStopped: return "stopped";
  }
  return "pending";
}

Matcher::Matcher(std::shared_ptr<const CompiledGrammar> grammar) : grammar_(std::move(grammar)) {}

void Matcher::clear() {
  dfa_state_ = grammar_->start();
  partial_.clear();
  min_confidence_ = 1.0;
}

Target Matcher::resolve(const Target& target) const {
  return target.kind == TargetKind::kDefault ? grammar_->grammar().default_target : target;
}

Command Matcher::make_command(int rule_index, double time_s) const {
  const Grammar& g = grammar_->grammar();
  const Rule& rule = g.rules[static_cast<std::size_t>(rule_index)];
  Command c;
  c.action = rule.action;
  c.rule = rule.name;
  c.target = resolve(rule.target);
  c.gestures = partial_;
  c.time_s = time_s;
  c.confidence = min_confidence_;
  for (int gesture : partial_) {
    if (auto it = g.modifiers.find(gesture); it != g.modifiers.end()) c.scale *= it->second;
  }
  c.parameters = rule.parameters;
  for (Parameter& p : c.parameters) {
    if (p.value.is_number && (p.value.unit == "m" || p.value.unit == "m/s")) p.value.number *= c.scale;
  }
  return c;
}

Matcher::Output Matcher::tick(double now_s) {
  Output out;
  if (!partial_.empty() && now_s - last_token_s_ > grammar_->grammar().timeout_s) {
    out.events.push_back({FeedbackEvent::Kind::kTimedOut, now_s, "timed out: '" + sequence_text(partial_) + "' discarded"});
    clear();
    state_ = State::kIdle;
  }
  return out;
}

Matcher::Output Matcher::push(const GestureToken& token) {
  Output out = tick(token.start_s);
  const Grammar& g = grammar_->grammar();
  const double t = token.end_s;
  if (token.gesture == kNullGesture || token.gesture < 0 || token.gesture >= kGestureCount) return out;
  // The global rules' commands: one gesture, fixed action.
  auto global_command = [&](const char* action, const Target& target) {
    Command c;
    c.action = action;
    c.target = resolve(target);
    c.gestures = {token.gesture};
    c.time_s = t;
    c.confidence = token.confidence;
    return c;
  };
  if (g.stop && token.gesture == *g.stop) {
    out.commands.push_back(global_command("stop", g.stop_target));
    out.events.push_back({FeedbackEvent::Kind::kStopped, t, "stopped"});
    clear();
    state_ = State::kIdle;
    return out;
  }
  if (g.cancel && token.gesture == *g.cancel) {
    if (!partial_.empty()) {
      out.events.push_back({FeedbackEvent::Kind::kCancelled, t, "cancelled: '" + sequence_text(partial_) + "'"});
    } else {
      out.commands.push_back(global_command("cancel", g.default_target));
      out.events.push_back({FeedbackEvent::Kind::kCancelled, t, "task cancelled"});
    }
    clear();
    state_ = State::kIdle;
    return out;
  }
  int next = grammar_->step(dfa_state_, token.gesture);
  if (next == CompiledGrammar::kDead) {
    std::vector<int> attempted = partial_;
    attempted.push_back(token.gesture);
    out.events.push_back({FeedbackEvent::Kind::kNotUnderstood, t, "not understood: '" + sequence_text(attempted) + "'"});
    const bool had_partial = !partial_.empty();
    clear();
    state_ = State::kIdle;
    // The token may start a new command: the user gave up on the old one and began again.
    next = had_partial ? grammar_->step(dfa_state_, token.gesture) : CompiledGrammar::kDead;
    if (next == CompiledGrammar::kDead) return out;
  }
  dfa_state_ = next;
  partial_.push_back(token.gesture);
  min_confidence_ = std::min(min_confidence_, token.confidence);
  last_token_s_ = t;
  if (const int rule = grammar_->accepting_rule(dfa_state_); rule >= 0) {
    Command command = make_command(rule, t);
    out.events.push_back({FeedbackEvent::Kind::kConfirmed, t, "confirmed: " + command.action});
    out.commands.push_back(std::move(command));
    clear();
    state_ = State::kConfirmed;
    return out;
  }
  state_ = State::kPending;
  const std::vector<int> expected = grammar_->next_gestures(dfa_state_);
  if (g.confirm && expected == std::vector<int>{*g.confirm}) {
    out.events.push_back({FeedbackEvent::Kind::kWaitingForConfirmation, t, "waiting for confirmation"});
  } else {
    out.events.push_back({FeedbackEvent::Kind::kPending, t, "pending: '" + sequence_text(partial_) + "'"});
  }
  return out;
}

}  // namespace digfleet::interpreter
