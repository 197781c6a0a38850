#pragma once
// A bench program's results written as indented JSON, for the analysis benches' --json.

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace digfleet::bench {

// Writes `report` to `path` (nothing when empty); false, with the flag and path named on stderr,
// when the file cannot be written.
inline bool write_json_report(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return true;
  std::ofstream out(path);
  out << report.dump(2) << "\n";
  if (!out) {
    std::fprintf(stderr, "--json %s: cannot write\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace digfleet::bench
