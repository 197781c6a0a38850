// Fuzz target for the interpreter: the input's first part is grammar text, the rest (after a
// 0 byte) a token stream. Parsing, compiling and matching must never crash, hang or leak.

#include <cstddef>
#include <cstdint>
#include <string>

#include "digfleet/interpreter/matcher.hpp"
#include "digfleet/interpreter/segmenter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace digfleet::interpreter;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string text = input.substr(0, split);
  auto grammar = parse_grammar(text, "fuzz.gram");
  if (grammar) {
    auto compiled = CompiledGrammar::compile(std::move(grammar).value());
    if (compiled && split != std::string::npos) {
      Matcher matcher(*compiled);
      double t = 0;
      for (std::size_t i = split + 1; i < input.size(); ++i) {
        const auto byte = static_cast<std::uint8_t>(input[i]);
        t += (byte >> 4) * 0.5;
        (void)matcher.push({byte % 14 - 1, t, t + 0.1, (byte & 7) / 7.0});
      }
      (void)matcher.tick(t + 100);
    }
  }
  // The segmenter on the raw bytes as a score stream.
  TokenSegmenter segmenter;
  ClassScores scores;
  for (std::size_t i = 0; i + kGestureCount <= size; i += kGestureCount) {
    scores.time_s += 0.19;
    for (int k = 0; k < kGestureCount; ++k)
      scores.probabilities[static_cast<std::size_t>(k)] = data[i + k] / 255.0;
    (void)segmenter.push(scores);
  }
  (void)segmenter.finish();
  return 0;
}
