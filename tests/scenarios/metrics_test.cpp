#include <gtest/gtest.h>

#include "digfleet/scenarios/metrics.hpp"
#include "digfleet/scenarios/runner.hpp"

namespace digfleet::scenarios {
namespace {

TEST(AlignTokens, CountsSubstitutionDeletionAndInsertion) {
  const TokenAlignment same = align_tokens({6, 1, 9}, {6, 1, 9});
  EXPECT_EQ(same.matches, 3);
  EXPECT_EQ(same.errors(), 0);
  const TokenAlignment sub = align_tokens({6, 1, 9}, {6, 2, 9});
  EXPECT_EQ(sub.substitutions, 1);
  EXPECT_EQ(sub.pairs[1], (std::pair<int, int>{1, 2}));
  const TokenAlignment del = align_tokens({6, 1, 9}, {6, 9});
  EXPECT_EQ(del.deletions, 1);
  EXPECT_EQ(del.matches, 2);
  const TokenAlignment ins = align_tokens({6, 9}, {6, 4, 9});
  EXPECT_EQ(ins.insertions, 1);
  EXPECT_EQ(ins.pairs[1], (std::pair<int, int>{-1, 4}));
}

// Expected 6 1 9, recognized 11 6 2 9: stop inserted first, 1 read as 2; 6 and 9 match.
TEST(MatchedIndices, PairsEachMatchWithItsPlaceInBothLists) {
  const auto pairs = matched_indices(align_tokens({6, 1, 9}, {11, 6, 2, 9}));
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {{0, 1}, {2, 3}};
  EXPECT_EQ(pairs, expected);
  EXPECT_TRUE(matched_indices(align_tokens({6, 1}, {})).empty());
}

TEST(TokenAccuracy, IsOneMinusErrorRateFlooredAtZero) {
  EXPECT_DOUBLE_EQ(token_accuracy(align_tokens({6, 1, 9}, {6, 1, 9})), 1.0);
  EXPECT_DOUBLE_EQ(token_accuracy(align_tokens({6, 1, 9, 9}, {6, 2, 9, 9})), 0.75);
  EXPECT_DOUBLE_EQ(token_accuracy(align_tokens({6}, {0, 1, 2, 3})), 0.0);
  EXPECT_DOUBLE_EQ(token_accuracy(align_tokens({}, {})), 1.0);
  EXPECT_DOUBLE_EQ(token_accuracy(align_tokens({}, {3})), 0.0);
}

TEST(SequenceCorrect, NeedsEveryGestureInOrderAndNothingExtra) {
  EXPECT_TRUE(sequence_correct({6, 9}, {6, 9}));
  EXPECT_FALSE(sequence_correct({6, 9}, {9, 6}));
  EXPECT_FALSE(sequence_correct({6, 9}, {6, 9, 9}));
  EXPECT_FALSE(sequence_correct({6, 9}, {6}));
}

IssuedCommand issued(const std::string& action, std::vector<std::string> robots) {
  IssuedCommand c;
  c.action = action;
  c.robots = std::move(robots);
  return c;
}

TEST(MatchCommands, InOrderByActionAndRobotExtrasAreFalse) {
  const std::vector<ExpectedCommand> expected = {{"approach", "r1"}, {"stop", ""}};
  CommandMatch m =
      match_commands(expected, {issued("approach", {"r1"}), issued("stop", {"r1", "r2"})});
  EXPECT_EQ(m.matched, 2);
  EXPECT_EQ(m.false_commands, 0);
  m = match_commands(expected, {issued("approach", {"r2"}), issued("stop", {"r1"})});
  EXPECT_EQ(m.matched, 0);  // the approach went to the wrong robot; stop is not next in order
  EXPECT_EQ(m.false_commands, 2);
  m = match_commands({}, {issued("follow", {"r1"})});
  EXPECT_EQ(m.false_commands, 1);
}

TEST(CheckOutcome, ReportsEachFailedCheckAsASentence) {
  ExpectedOutcome expect;
  expect.robots.push_back({"r1", Vec2{10, 5}, 1.0, "reached"});
  expect.max_time_s = 20;
  RunFacts facts;
  facts.expected_tokens = {6, 9};
  facts.recognized_tokens = {6};
  facts.check_commands = true;
  facts.expected_commands = {{"approach", "r1"}};
  facts.commands = {issued("approach", {"r1"})};
  facts.commands[0].time_s = 25;
  facts.robots = {{"r1", {12, 5, 0}, "moving"}};
  facts.collisions = 2;
  const auto failed = check_outcome(expect, facts);
  ASSERT_EQ(failed.size(), 5u);
  EXPECT_EQ(failed[0], "tokens: expected [beckoning, thumbs-up], recognized [beckoning]");
  EXPECT_EQ(failed[1], "max_time_s: the last command came at 25.00 s, after 20.00 s");
  EXPECT_EQ(failed[2],
            "robot 'r1': ended at (12.00, 5.00), 2.00 m from (10.00, 5.00), more than 1.00 m");
  EXPECT_EQ(failed[3], "robot 'r1': status moving, expected reached");
  EXPECT_EQ(failed[4], "collisions: 2, at most 0 allowed");
}

TEST(CheckOutcome, AllChecksHoldingIsSuccess) {
  ExpectedOutcome expect;
  expect.robots.push_back({"r1", Vec2{10, 5}, 1.0, ""});
  RunFacts facts;
  facts.expected_tokens = {6, 9};
  facts.recognized_tokens = {6, 9};
  facts.robots = {{"r1", {10.5, 5, 0}, "reached"}};
  EXPECT_TRUE(check_outcome(expect, facts).empty());
}

RunSummary summary(double distance, std::vector<int> expected, std::vector<int> recognized) {
  RunSummary r;
  r.distance_m = distance;
  r.sequence_correct = expected == recognized;
  r.expected_tokens = std::move(expected);
  r.recognized_tokens = std::move(recognized);
  r.expected_commands = 1;
  r.matched_commands = r.sequence_correct ? 1 : 0;
  r.condition = "street";
  r.sim_time_s = 60;
  r.null_time_s = 1800;
  r.wall_time_s = 30;
  return r;
}

TEST(EvaluateRuns, AggregatesAccuracyByBandAndConfusion) {
  std::vector<RunSummary> runs = {summary(5, {6, 9}, {6, 9}), summary(15, {6, 1, 9}, {6, 2, 9}),
                                  summary(25, {0, 9}, {0, 9})};
  runs[1].false_commands = 1;
  const Evaluation e = evaluate_runs(runs, {0, 10, 20, 30});
  EXPECT_EQ(e.sequences, 3);
  EXPECT_NEAR(e.sequence_accuracy, 2.0 / 3, 1e-12);
  EXPECT_NEAR(e.token_accuracy, 6.0 / 7, 1e-12);
  EXPECT_NEAR(e.command_success_rate, 2.0 / 3, 1e-12);
  EXPECT_EQ(e.false_commands, 1);
  EXPECT_NEAR(e.false_commands_per_hour, 1.0 / 1.5, 1e-12);  // 3 x 1800 s of null time
  ASSERT_EQ(e.by_distance.size(), 3u);
  EXPECT_EQ(e.by_distance[1].sequences, 1);
  EXPECT_DOUBLE_EQ(e.by_distance[1].sequence_accuracy, 0.0);
  EXPECT_DOUBLE_EQ(e.by_distance[0].sequence_accuracy, 1.0);
  EXPECT_EQ(e.confusion[1][2], 1);
  EXPECT_EQ(e.confusion[9][9], 3);
  EXPECT_DOUBLE_EQ(e.wall_time_per_sim_minute_s, 30.0);
  ASSERT_EQ(e.by_condition.size(), 1u);
  EXPECT_EQ(e.by_condition[0].condition, "street");
}

// The false tokens a stream issues are counted under their own class, the missed ones under the
// class that was signed: stop (class 11) inserted twice, class 6 missed once.
TEST(EvaluateRuns, CountsInsertionsAndDeletionsByClass) {
  const std::vector<RunSummary> runs = {summary(5, {6, 1}, {11, 6, 11, 1}),
                                        summary(15, {6, 1}, {1}), summary(25, {0, 3}, {0, 4})};
  const Evaluation e = evaluate_runs(runs, {0, 10, 20, 30});
  EXPECT_EQ(e.insertions, 2);
  EXPECT_EQ(e.deletions, 1);
  EXPECT_EQ(e.substitutions, 1);
  ASSERT_EQ(e.insertions_by_class.size(), 13u);
  ASSERT_EQ(e.deletions_by_class.size(), 13u);
  EXPECT_EQ(e.insertions_by_class[11], 2);
  EXPECT_EQ(e.deletions_by_class[6], 1);
  int inserted = 0, deleted = 0;
  for (int c = 0; c < 13; ++c) {
    inserted += e.insertions_by_class[static_cast<std::size_t>(c)];
    deleted += e.deletions_by_class[static_cast<std::size_t>(c)];
  }
  EXPECT_EQ(inserted, 2);
  EXPECT_EQ(deleted, 1);
  EXPECT_EQ(e.confusion[3][4], 1);
}

// The same counts as JSON (`evaluate` and `eval-stream` write it): by class name, nonzero only.
TEST(TokenBreakdownJson, NamesTheClassesOfTheInsertionsAndDeletions) {
  const std::vector<RunSummary> runs = {summary(5, {6, 1}, {11, 6, 11, 1}),
                                        summary(15, {6, 1}, {1}), summary(25, {0, 3}, {0, 4})};
  const std::string text = token_breakdown_json(evaluate_runs(runs, {0, 10, 20, 30}));
  EXPECT_NE(text.find(R"("token_errors":{"deletions":1,"deletions_by_class":{"beckoning":1},)"
                      R"("insertions":2,"insertions_by_class":{"stop":2},"substitutions":1})"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(R"("by_distance":[{"max":10.0,"min":0.0,"sequence_accuracy":0.0,)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(R"("by_condition":[{"condition":"street","sequence_accuracy":0.0,)"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace digfleet::scenarios
