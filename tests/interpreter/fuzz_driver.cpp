// A portable driver for libFuzzer targets: seeds from files, then a bounded number of
// deterministic mutations (byte flips, inserts, deletes, splices of seed pieces).
// Usage: fuzz_driver ITERATIONS [SEED_FILE...]

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "digfleet/core/rng.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s ITERATIONS [SEED_FILE...]\n", argv[0]);
    return 2;
  }
  const long iterations = std::stol(argv[1]);
  std::vector<std::string> corpus = {"", "a = beckoning -> x()\n",
                                     std::string("a = beckoning thumbs-up -> x()\0\x17\x8a", 33)};
  for (int i = 2; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "%s: cannot open seed file\n", argv[i]);
      return 2;
    }
    std::string seed((std::istreambuf_iterator<char>(in)), {});
    corpus.push_back(seed);
    corpus.push_back(seed + '\0' + "\x07\x19\x1a\x6b\x0a\x33\x09\x7c");
  }
  digfleet::Rng rng(20261213);
  static const std::vector<std::string> kPieces = {
      "(",         ")",    "|",    "*",       "+",         "?",     "->",
      "=",         "\n",   "#",    "\"",      " ",         "1.5 m", "beckoning",
      "thumbs-up", "stop", "null", "option ", "modifier ", "to all"};
  for (long n = 0; n < iterations; ++n) {
    std::string input =
        corpus[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(corpus.size()) - 1))];
    const int edits = rng.uniform_int(1, 8);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at =
          input.empty()
              ? 0
              : static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(input.size())));
      switch (rng.uniform_int(0, 3)) {
        case 0:
          if (at < input.size()) input[at] = static_cast<char>(rng.uniform_int(0, 255));
          break;
        case 1:
          input.insert(at, kPieces[static_cast<std::size_t>(
                               rng.uniform_int(0, static_cast<int>(kPieces.size()) - 1))]);
          break;
        case 2:
          if (at < input.size()) input.erase(at, static_cast<std::size_t>(rng.uniform_int(1, 6)));
          break;
        default:
          input.insert(at, 1, static_cast<char>(rng.uniform_int(0, 255)));
          break;
      }
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  }
  std::printf("fuzz driver: %ld inputs, no crash\n", iterations);
  return 0;
}
