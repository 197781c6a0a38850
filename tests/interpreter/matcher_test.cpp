#include "digfleet/interpreter/matcher.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace digfleet::interpreter {
namespace {

const std::filesystem::path kGrammars = DIGFLEET_GRAMMAR_DIR;

std::shared_ptr<const CompiledGrammar> assistive() {
  static const auto grammar = [] {
    auto g = load_compiled_grammar(kGrammars / "assistive.gram");
    if (!g) throw std::runtime_error(g.error().message);
    return *g;
  }();
  return grammar;
}

std::vector<int> ids(const std::string& names) {
  std::vector<int> out;
  std::stringstream in(names);
  std::string name;
  while (in >> name) out.push_back(gesture_id(name).value());
  return out;
}

struct Outcome {
  std::vector<Command> commands;
  std::vector<FeedbackEvent> events;
};

Outcome run(const std::shared_ptr<const CompiledGrammar>& grammar, const std::string& names,
            double spacing_s = 1.0) {
  Matcher matcher(grammar);
  Outcome r;
  double t = 0;
  for (int g : ids(names)) {
    auto out = matcher.push({g, t, t + 0.5, 0.9});
    r.commands.insert(r.commands.end(), out.commands.begin(), out.commands.end());
    r.events.insert(r.events.end(), out.events.begin(), out.events.end());
    t += spacing_s;
  }
  return r;
}

struct Case {
  const char* tokens;
  const char* action;
  const char* target;
  const char* parameter;  // name=value of a numeric parameter to check ("" for none)
  double value;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.tokens;
}

class DefaultGrammar : public ::testing::TestWithParam<Case> {};

TEST_P(DefaultGrammar, SequenceGivesItsCommand) {
  const Case& c = GetParam();
  const Outcome r = run(assistive(), c.tokens);
  ASSERT_EQ(r.commands.size(), 1u) << c.tokens;
  EXPECT_EQ(r.commands[0].action, c.action);
  EXPECT_EQ(target_string(r.commands[0].target), c.target);
  if (std::string(c.parameter).size() > 0) {
    const Parameter* p = r.commands[0].find(c.parameter);
    ASSERT_NE(p, nullptr) << c.parameter;
    EXPECT_DOUBLE_EQ(p->value.number, c.value);
  }
  const auto expected_event = r.commands[0].action == "stop"     ? FeedbackEvent::Kind::kStopped
                              : r.commands[0].action == "cancel" ? FeedbackEvent::Kind::kCancelled
                                                                 : FeedbackEvent::Kind::kConfirmed;
  EXPECT_EQ(r.events.back().kind, expected_event);
}

INSTANTIATE_TEST_SUITE_P(
    EveryRule, DefaultGrammar,
    ::testing::Values(
        Case{"beckoning thumbs-up", "approach", "nearest", "distance", 3.0},
        Case{"beckoning go-up thumbs-up", "approach", "nearest", "distance", 6.0},
        Case{"beckoning go-up go-up thumbs-up", "approach", "nearest", "distance", 12.0},
        Case{"beckoning go-down thumbs-up", "approach", "nearest", "distance", 1.5},
        Case{"beckoning go-up go-down thumbs-up", "approach", "nearest", "distance", 3.0},
        Case{"go-back thumbs-up", "back_away", "nearest", "distance", 1.0},
        Case{"go-back go-up thumbs-up", "back_away", "nearest", "distance", 2.0},
        Case{"move-right thumbs-up", "move_lateral", "nearest", "distance", 1.0},
        Case{"move-left go-down thumbs-up", "move_lateral", "nearest", "distance", 0.5},
        Case{"turn-around thumbs-up", "turn", "nearest", "angle", 180.0},
        Case{"follow-me thumbs-up", "follow", "nearest", "speed", 0.8},
        Case{"follow-me go-up thumbs-up", "follow", "nearest", "speed", 1.6},
        Case{"pointing thumbs-up", "go_to", "nearest", "max_range", 30.0},
        Case{"pointing beckoning thumbs-up", "approach", "pointed", "distance", 3.0},
        Case{"pointing beckoning go-up thumbs-up", "approach", "pointed", "distance", 6.0},
        Case{"pointing go-back thumbs-up", "back_away", "pointed", "distance", 1.0},
        Case{"pointing follow-me thumbs-up", "follow", "pointed", "distance", 1.5},
        Case{"pointing turn-around thumbs-up", "turn", "pointed", "angle", 180.0},
        Case{"beckoning beckoning thumbs-up", "approach", "all", "distance", 3.0},
        Case{"follow-me follow-me thumbs-up", "follow", "all", "distance", 2.0},
        Case{"go-back go-back thumbs-up", "back_away", "all", "distance", 2.0},
        Case{"stop", "stop", "all", "", 0.0}, Case{"thumbs-down", "cancel", "nearest", "", 0.0}),
    [](const auto& info) {
      std::string name = info.param.tokens;
      for (char& ch : name) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return name;
    });

// Stop in the middle of every multi-step command: one stop command, nothing else, input cleared.
TEST(DefaultGrammar, StopPreemptsEveryMultiStepCommandAtEveryPoint) {
  const auto& rules = assistive()->grammar().rules;
  for (const char* sequence :
       {"beckoning go-up thumbs-up", "go-back go-down thumbs-up", "move-right go-up thumbs-up",
        "move-left thumbs-up", "turn-around thumbs-up", "follow-me go-up thumbs-up",
        "pointing thumbs-up", "pointing beckoning thumbs-up", "pointing go-back thumbs-up",
        "pointing follow-me thumbs-up", "pointing turn-around thumbs-up",
        "beckoning beckoning thumbs-up", "follow-me follow-me thumbs-up",
        "go-back go-back thumbs-up"}) {
    const auto gestures = ids(sequence);
    for (std::size_t cut = 1; cut < gestures.size(); ++cut) {
      std::string prefix;
      for (std::size_t k = 0; k < cut; ++k) prefix += std::string(gesture_name(gestures[k])) + " ";
      // The rest of the original sequence after the stop starts over and does not complete it.
      const Outcome r = run(assistive(), prefix + "stop thumbs-up");
      ASSERT_EQ(r.commands.size(), 1u) << prefix;
      EXPECT_EQ(r.commands[0].action, "stop") << prefix;
      EXPECT_EQ(target_string(r.commands[0].target), "all");
    }
  }
  EXPECT_EQ(rules.size(), 14u);
}

TEST(DefaultGrammar, WaitsForConfirmationBeforeMoving) {
  Matcher matcher(assistive());
  auto out = matcher.push({gesture_id("beckoning").value(), 0, 0.5, 0.9});
  EXPECT_TRUE(out.commands.empty());
  EXPECT_EQ(matcher.state(), Matcher::State::kPending);
  out = matcher.push({gesture_id("pointing").value(), 1, 1.5, 0.9});  // not a continuation
  EXPECT_EQ(out.events.front().kind, FeedbackEvent::Kind::kNotUnderstood);
  EXPECT_EQ(matcher.partial(), ids("pointing"));  // pointing starts a new command
  out = matcher.push({gesture_id("turn-around").value(), 2, 2.5, 0.9});
  EXPECT_EQ(out.events.back().kind, FeedbackEvent::Kind::kWaitingForConfirmation);
  EXPECT_EQ(out.events.back().message, "waiting for confirmation");
  out = matcher.push({gesture_id("thumbs-up").value(), 3, 3.5, 0.7});
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].action, "turn");
  EXPECT_EQ(out.commands[0].confidence, 0.7);
  EXPECT_EQ(matcher.state(), Matcher::State::kConfirmed);
}

TEST(DefaultGrammar, ThumbsDownCancelsThePendingCommandOrTheTask) {
  const Outcome pending = run(assistive(), "beckoning go-up thumbs-down thumbs-up");
  EXPECT_TRUE(pending.commands.empty());
  EXPECT_EQ(pending.events[2].kind, FeedbackEvent::Kind::kCancelled);
  EXPECT_EQ(pending.events[3].kind, FeedbackEvent::Kind::kNotUnderstood);  // a lone thumbs-up
  const Outcome idle = run(assistive(), "thumbs-down");
  ASSERT_EQ(idle.commands.size(), 1u);
  EXPECT_EQ(idle.commands[0].action, "cancel");
}

TEST(DefaultGrammar, ATimeoutBetweenTokensDiscardsTheHalfFinishedSequence) {
  const Outcome slow = run(assistive(), "beckoning thumbs-up", 7.0);  // 6.5 s gap > 6 s
  EXPECT_TRUE(slow.commands.empty());
  EXPECT_EQ(slow.events[1].kind, FeedbackEvent::Kind::kTimedOut);
  const Outcome in_time = run(assistive(), "beckoning thumbs-up", 6.0);  // 5.5 s gap
  EXPECT_EQ(in_time.commands.size(), 1u);
  Matcher matcher(assistive());
  (void)matcher.push({gesture_id("follow-me").value(), 0, 0.5, 0.9});
  EXPECT_TRUE(matcher.tick(6.0).events.empty());
  const auto out = matcher.tick(6.6);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, FeedbackEvent::Kind::kTimedOut);
  EXPECT_EQ(matcher.state(), Matcher::State::kIdle);
}

TEST(DefaultGrammar, ScratchingTheHeadIsNoCommand) {
  // Lone gestures and modifiers without a command never move a robot.
  for (const char* noise :
       {"thumbs-up", "go-up", "go-down", "go-up go-down thumbs-up", "move-left move-right"}) {
    EXPECT_TRUE(run(assistive(), noise).commands.empty()) << noise;
  }
}

TEST(FactoryGrammar, ImmediateCommandsWithoutConfirmation) {
  auto grammar = load_compiled_grammar(kGrammars / "factory.gram");
  ASSERT_TRUE(grammar.ok()) << grammar.error().message;
  const Outcome r = run(*grammar, "beckoning go-up go-up thumbs-up turn-around turn-around");
  ASSERT_EQ(r.commands.size(), 3u);
  EXPECT_EQ(r.commands[0].action, "drive");
  EXPECT_EQ(target_string(r.commands[0].target), "forklift-1");
  EXPECT_EQ(r.commands[1].action, "set_speed");
  EXPECT_DOUBLE_EQ(r.commands[1].find("speed")->value.number, 0.6 * 1.5 * 1.5);
  EXPECT_EQ(r.commands[2].action, "dock");
  EXPECT_EQ(r.commands[2].find("station")->value.text, "bay-3");
  const Outcome fast_timeout = run(*grammar, "pointing follow-me", 3.6);
  EXPECT_EQ(fast_timeout.commands.size(), 1u);  // follow-me alone is escort after the timeout
  EXPECT_EQ(fast_timeout.commands[0].action, "follow");
}

}  // namespace
}  // namespace digfleet::interpreter
