#include "digfleet/interpreter/grammar.hpp"

#include <gtest/gtest.h>

#include "digfleet/interpreter/matcher.hpp"

namespace digfleet::interpreter {
namespace {

const std::filesystem::path kGrammars = DIGFLEET_GRAMMAR_DIR;

std::string compile_error(const std::string& text) {
  auto grammar = parse_grammar(text, "test.gram");
  if (!grammar) return grammar.error().message;
  auto compiled = CompiledGrammar::compile(std::move(grammar).value());
  return compiled ? "" : compiled.error().message;
}

TEST(GrammarParser, ParsesPatternsActionsParametersAndTargets) {
  auto g = parse_grammar(
      "# a comment\n"
      "grammar demo\n"
      "option timeout = 4.5 s\n"
      "modifier go-up = 2\n"
      "come = beckoning (go-up | go-down)* thumbs-up? -> approach(distance = 1.5 m, mode = gentle, "
      "who = \"Ada\") to alpha\n",
      "demo.gram");
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->name, "demo");
  EXPECT_EQ(g->timeout_s, 4.5);
  EXPECT_EQ(g->modifiers.at(1), 2.0);
  ASSERT_EQ(g->rules.size(), 1u);
  const Rule& r = g->rules[0];
  EXPECT_EQ(r.name, "come");
  EXPECT_EQ(r.action, "approach");
  ASSERT_EQ(r.parameters.size(), 3u);
  EXPECT_EQ(r.parameters[0].value.unit, "m");
  EXPECT_EQ(r.parameters[0].value.number, 1.5);
  EXPECT_EQ(r.parameters[1].value.text, "gentle");
  EXPECT_EQ(r.parameters[2].value.text, "Ada");
  EXPECT_EQ(r.target.kind, TargetKind::kNamed);
  EXPECT_EQ(r.target.name, "alpha");
  EXPECT_EQ(r.pattern.children.size(), 3u);
  EXPECT_EQ(r.where.line, 5);
  EXPECT_EQ(r.where.column, 1);
}

TEST(GrammarParser, AParenthesisMaySpanLines) {
  EXPECT_EQ(compile_error("a = beckoning (go-up |\n   go-down) thumbs-up -> x()\n"), "");
}

struct BadGrammar {
  const char* name;
  const char* text;
  const char* message;
};
void PrintTo(const BadGrammar& b, std::ostream* os) {
  *os << b.name;
}

class RejectsGrammar : public ::testing::TestWithParam<BadGrammar> {};

TEST_P(RejectsGrammar, WithFileLineAndColumn) {
  EXPECT_EQ(compile_error(GetParam().text), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    AtLoadTime, RejectsGrammar,
    ::testing::Values(
        BadGrammar{"MissingArrow", "a = beckoning thumbs-up approach()\n",
                   "test.gram:1:25: unknown gesture 'approach'"},
        BadGrammar{"SyntaxError", "a = beckoning ) -> x()\n",
                   "test.gram:1:15: expected '->' and an action, found ')'"},
        BadGrammar{"UnknownGesture", "\n\nwave_rule = wave thumbs-up -> x()\n",
                   "test.gram:3:13: unknown gesture 'wave'"},
        BadGrammar{"UnclosedParenthesis", "a = (beckoning | go-up -> x()\n",
                   "test.gram:1:24: expected '|' or ')', found '->' (the '(' at line 1, column 5 "
                   "is not closed)"},
        BadGrammar{"UnknownUnit", "a = beckoning -> x(d = 3 km)\n",
                   "test.gram:1:26: unknown unit 'km' (m, s, deg, m/s, x)"},
        BadGrammar{"UnknownOption", "option speed = 3\na = beckoning -> x()\n",
                   "test.gram:1:8: unknown option 'speed' (timeout, confirm, cancel, stop, "
                   "stop_target, default_target)"},
        BadGrammar{"DuplicateRule", "a = beckoning -> x()\na = go-back -> y()\n",
                   "test.gram:2:1: rule 'a' is defined twice"},
        BadGrammar{"NoRules", "# nothing\n", "test.gram:1:1: the grammar defines no rules"},
        BadGrammar{"Ambiguous",
                   "a = beckoning go-up* thumbs-up -> x()\nb = beckoning (go-up | go-down) "
                   "thumbs-up -> y()\n",
                   "test.gram:2:1: rules 'a' (line 1) and 'b' are ambiguous: both accept "
                   "'beckoning go-up thumbs-up'"},
        BadGrammar{"Unreachable", "a = beckoning -> x()\nb = beckoning thumbs-up -> y()\n",
                   "test.gram:2:1: rule 'b' is unreachable: rule 'a' fires first on 'beckoning'"},
        BadGrammar{
            "UsesStop", "option stop = stop\na = beckoning stop -> x()\n",
            "test.gram:2:15: rule 'a' uses 'stop', which the global stop rule always takes first"},
        BadGrammar{
            "UsesStopByDefault", "a = beckoning stop -> x()\n",
            "test.gram:1:15: rule 'a' uses 'stop', which the global stop rule always takes first"},
        BadGrammar{
            "DisablesStop", "option stop = none\na = beckoning -> x()\n",
            "test.gram:1:15: the stop gesture cannot be disabled: stop must always pre-empt"},
        BadGrammar{"UsesNull", "a = null -> x()\n",
                   "test.gram:1:5: rule 'a' uses 'null', which is never a token"},
        BadGrammar{"EmptySequence", "a = beckoning? -> x()\n",
                   "test.gram:1:1: rule 'a' accepts the empty sequence"},
        BadGrammar{"BadCharacter", "a = beckoning; -> x()\n",
                   "test.gram:1:14: unexpected character ';'"},
        BadGrammar{"RuleNamedAfterGesture", "stop = beckoning -> x()\n",
                   "test.gram:1:1: a rule cannot be named after a gesture ('stop')"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(GrammarLoader, ReportsAMissingFile) {
  auto g = load_grammar("/nonexistent/x.gram");
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.error().message, "/nonexistent/x.gram: cannot open grammar file");
}

// The contract every shipped grammar passes: it compiles, and every rule fires on its own
// shortest sequence with its own action.
class ShippedGrammar : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedGrammar, CompilesAndEveryRuleFires) {
  auto compiled = load_compiled_grammar(kGrammars / GetParam());
  ASSERT_TRUE(compiled.ok()) << compiled.error().message;
  const auto& g = **compiled;
  std::vector<bool> fired(g.grammar().rules.size(), false);
  // Breadth-first over token sequences up to length 5 from idle.
  std::vector<std::vector<int>> frontier = {{}};
  for (int depth = 0; depth < 5; ++depth) {
    std::vector<std::vector<int>> next;
    for (const auto& seq : frontier) {
      for (int gesture = 0; gesture < kGestureCount; ++gesture) {
        Matcher m(*compiled);
        Matcher::Output out;
        for (int s : seq) (void)m.push({s, 0, 0, 1});
        out = m.push({gesture, 0, 0, 1});
        for (const auto& c : out.commands) {
          for (std::size_t r = 0; r < g.grammar().rules.size(); ++r) {
            if (c.rule == g.grammar().rules[r].name) fired[r] = true;
          }
        }
        if (m.state() == Matcher::State::kPending) {
          auto extended = seq;
          extended.push_back(gesture);
          next.push_back(extended);
        }
      }
    }
    frontier = std::move(next);
  }
  for (std::size_t r = 0; r < fired.size(); ++r) EXPECT_TRUE(fired[r]) << g.grammar().rules[r].name;
}

INSTANTIATE_TEST_SUITE_P(Files, ShippedGrammar, ::testing::Values("assistive.gram", "factory.gram"),
                         [](const auto& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

}  // namespace
}  // namespace digfleet::interpreter
