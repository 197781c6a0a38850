// Interpreter throughput: tokens per second through the matcher (default grammar) and score
// windows per second through the segmenter. Run: build/bench/bench_interpreter

#include <benchmark/benchmark.h>

#include "digfleet/core/rng.hpp"
#include "digfleet/interpreter/matcher.hpp"
#include "digfleet/interpreter/segmenter.hpp"

namespace {

using namespace digfleet::interpreter;

void BM_MatcherTokens(benchmark::State& state) {
  auto grammar = load_compiled_grammar(std::string(DIGFLEET_GRAMMAR_DIR) + "/assistive.gram");
  if (!grammar) {
    state.SkipWithError(grammar.error().message.c_str());
    return;
  }
  // A realistic stream: the default grammar's commands, with stray tokens and cancels between.
  digfleet::Rng rng(1);
  std::vector<GestureToken> tokens;
  double t = 0;
  for (int i = 0; i < 4096; ++i) {
    t += rng.uniform(0.5, 2.0);
    tokens.push_back({rng.uniform_int(0, kGestureCount - 2), t, t + 0.4, 0.9});
  }
  Matcher matcher(*grammar);
  std::size_t i = 0, commands = 0;
  double offset = 0;
  for (auto _ : state) {
    GestureToken token = tokens[i % tokens.size()];
    if (i % tokens.size() == 0) offset += t + 10;
    token.start_s += offset;
    token.end_s += offset;
    commands += matcher.push(token).commands.size();
    ++i;
  }
  state.counters["tokens_per_s"] =
      benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
  state.counters["commands"] = static_cast<double>(commands);
}
BENCHMARK(BM_MatcherTokens);

void BM_SegmenterWindows(benchmark::State& state) {
  TokenSegmenter segmenter;
  digfleet::Rng rng(2);
  ClassScores scores;
  std::size_t windows = 0;
  for (auto _ : state) {
    scores.time_s += 0.19;
    const int gesture = static_cast<int>((windows / 10) % kGestureCount);
    scores.probabilities.fill(0.02);
    scores.probabilities[static_cast<std::size_t>(gesture)] = rng.uniform(0.3, 1.0);
    benchmark::DoNotOptimize(segmenter.push(scores));
    ++windows;
  }
  state.counters["windows_per_s"] =
      benchmark::Counter(static_cast<double>(windows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SegmenterWindows);

}  // namespace

BENCHMARK_MAIN();
