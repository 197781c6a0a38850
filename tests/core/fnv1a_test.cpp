#include "digfleet/core/fnv1a.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

namespace digfleet {
namespace {

TEST(Fnv1a, MatchesThePublishedTestVectors) {
  // The reference values of the FNV authors' test suite (64-bit FNV-1a).
  EXPECT_EQ(fnv1a(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, ContinuesAcrossPiecesAsOverTheWhole) {
  EXPECT_EQ(fnv1a("bar", fnv1a("foo")), fnv1a("foobar"));
}

TEST(Fnv1a, HashesAFileAsItsBytesAndAMissingFileAsNothing) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("digfleet_fnv1a_test_" + std::to_string(::getpid()) + ".bin");
  std::string bytes(200000, '\0');  // longer than one read buffer, with zero bytes in it
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7 % 251);
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(fnv1a_file(path), fnv1a(bytes));
  std::filesystem::remove(path);
  EXPECT_EQ(fnv1a_file(path), std::nullopt);
}

}  // namespace
}  // namespace digfleet
