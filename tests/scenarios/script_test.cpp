#include <gtest/gtest.h>

#include "digfleet/scenarios/script.hpp"

namespace digfleet::scenarios {
namespace {

std::shared_ptr<const interpreter::CompiledGrammar> assistive() {
  auto g = interpreter::load_compiled_grammar(default_grammar_file());
  EXPECT_TRUE(g.ok()) << g.error().message;
  return g.value();
}

Scenario two_people() {
  Scenario s;
  s.file = "s.yaml";
  s.people.push_back({"ann", {}, {}, 0, 0.25, {}, false, 1});
  s.people.push_back({"bob", {}, {}, 0, 0.25, {}, false, 2});
  return s;
}

TEST(GestureDuration, IsTheGeneratorsRaisePerformLowerTimeAndZeroForNull) {
  EXPECT_GT(gesture_duration_s(6), 1.0);  // beckoning: three cycles plus raise and lower
  EXPECT_DOUBLE_EQ(gesture_duration_s(12), 0.0);
  EXPECT_DOUBLE_EQ(gesture_duration_s(-1), 0.0);
}

TEST(ResolveScript, PausesChainAfterThePreviousGestureAndCuesReturnToNull) {
  Scenario s = two_people();
  s.script = {{"ann", 6, 2.0, 1.5, 3}, {"ann", 9, std::nullopt, 1.0, 4}};
  const auto grammar = assistive();
  const Result<ResolvedScript> r = resolve_script(s, *grammar, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->gestures.size(), 2u);
  const double beckoning_end = 2.0 + gesture_duration_s(6);
  EXPECT_DOUBLE_EQ(r->gestures[0].end_s, beckoning_end);
  EXPECT_DOUBLE_EQ(r->gestures[1].start_s, beckoning_end + 1.0);
  EXPECT_DOUBLE_EQ(r->end_s, beckoning_end + 1.0 + gesture_duration_s(9));
  const auto& cues = r->cues.at("ann");
  ASSERT_EQ(cues.size(), 4u);
  EXPECT_EQ(cues[0].gesture, synth::Gesture::kBeckoning);
  EXPECT_EQ(cues[1].gesture, synth::Gesture::kNull);
  EXPECT_DOUBLE_EQ(cues[1].start_s, beckoning_end);
  EXPECT_EQ(r->expected_tokens, (std::vector<int>{6, 9}));
}

TEST(ResolveScript, ExpectedTokensGoPersonByPersonInTheScenarioOrder) {
  Scenario s = two_people();
  s.script = {{"bob", 0, 1.0, 0, 5}, {"ann", 6, 2.0, 0, 6}, {"bob", 9, 12.0, 0, 7}};
  const auto grammar = assistive();
  const Result<ResolvedScript> r = resolve_script(s, *grammar, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->expected_tokens, (std::vector<int>{6, 0, 9}));
}

TEST(ResolveScript, OverlappingGesturesOfOnePersonAreRejectedWithTheLine) {
  Scenario s = two_people();
  s.script = {{"ann", 6, 2.0, 0, 3}, {"ann", 9, 2.5, 0, 4}};
  const auto grammar = assistive();
  const Result<ResolvedScript> r = resolve_script(s, *grammar, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind(
                "s.yaml:4: script: gesture 'thumbs-up' of person 'ann' starts at 2.5", 0),
            0u)
      << r.error().message;
}

TEST(GenerateCommand, EveryDrawIsAcceptedExactlyAtItsLastGesture) {
  const auto grammar = assistive();
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Result<GeneratedCommand> c = generate_command(*grammar, rng, 3, 5);
    ASSERT_TRUE(c.ok()) << c.error().message;
    ASSERT_GE(c->gestures.size(), 3u);
    ASSERT_LE(c->gestures.size(), 5u);
    interpreter::Matcher matcher(grammar);
    for (std::size_t k = 0; k < c->gestures.size(); ++k) {
      const auto out = matcher.push({c->gestures[k], 2.0 * k, 2.0 * k + 1, 0.9});
      if (k + 1 < c->gestures.size()) {
        ASSERT_TRUE(out.commands.empty()) << "fired early at gesture " << k;
      } else {
        ASSERT_EQ(out.commands.size(), 1u);
        EXPECT_EQ(out.commands[0].rule,
                  grammar->grammar().rules[static_cast<std::size_t>(c->rule)].name);
        EXPECT_NE(out.commands[0].target.kind, interpreter::TargetKind::kPointed);
      }
    }
  }
}

TEST(GenerateCommand, SameSeedSameCommandAndLengthsVary) {
  const auto grammar = assistive();
  Rng a(3), b(3);
  std::set<std::size_t> lengths;
  for (int i = 0; i < 50; ++i) {
    const auto x = generate_command(*grammar, a, 3, 5);
    const auto y = generate_command(*grammar, b, 3, 5);
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(x->gestures, y->gestures);
    lengths.insert(x->gestures.size());
  }
  EXPECT_EQ(lengths, (std::set<std::size_t>{3, 4, 5}));
}

TEST(GenerateCommand, ImpossibleLengthIsAnError) {
  const auto grammar = assistive();
  Rng rng(1);
  const auto c = generate_command(*grammar, rng, 1, 1);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message, "grammar 'assistive' has no command of 1 to 1 gestures");
}

TEST(ResolveScript, GeneratedScriptExpectsItsGesturesAndItsRulesAction) {
  Scenario s = two_people();
  s.generated = GeneratedScript{"bob", 3, 5, 1.0, 1.5};
  const auto grammar = assistive();
  const Result<ResolvedScript> r = resolve_script(s, *grammar, 11);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->generated_commands.size(), 1u);
  EXPECT_EQ(r->expected_tokens.size(), r->gestures.size());
  EXPECT_DOUBLE_EQ(r->gestures.front().start_s, 1.0);
  for (const auto& g : r->gestures) EXPECT_EQ(g.person, "bob");
}

}  // namespace
}  // namespace digfleet::scenarios
