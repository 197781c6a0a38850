#include "json_lines.hpp"

#include <fstream>
#include <string>

namespace digfleet::app {

Status read_json_lines(const std::filesystem::path& path,
                       const std::function<bool(const nlohmann::json&)>& take) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot be read"};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    try {
      if (!take(nlohmann::json::parse(line))) break;
    } catch (const std::exception& e) {
      return Error{path.string() + ":" + std::to_string(number) + ": " + e.what()};
    }
  }
  return Status::success();
}

}  // namespace digfleet::app
