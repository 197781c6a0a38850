#pragma once
// FNV-1a, 64 bits: a content fingerprint that is the same on every build and platform (for cache
// records, not for security).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string_view>

namespace digfleet {

inline constexpr std::uint64_t kFnv1aOffset = 14695981039346656037ULL;

// Continues `hash` over `bytes`; fnv1a("") is kFnv1aOffset.
constexpr std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = kFnv1aOffset) {
  for (const char ch : bytes) hash = (hash ^ static_cast<unsigned char>(ch)) * 1099511628211ULL;
  return hash;
}

// The hash of a file's bytes, or nothing when it cannot be read.
inline std::optional<std::uint64_t> fnv1a_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::uint64_t hash = kFnv1aOffset;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    hash = fnv1a(std::string_view(buffer, static_cast<std::size_t>(in.gcount())), hash);
    if (!in) break;
  }
  if (in.bad()) return std::nullopt;
  return hash;
}

}  // namespace digfleet
