#pragma once
// The JSON-lines files the commands read (a dataset's manifest.jsonl, eval --predictions), one
// reader for all of them so that a bad line is named the same way everywhere.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "digfleet/core/result.hpp"

namespace digfleet::app {

// Calls `take(entry)` for each non-empty line of `path` in order, until it returns false. An
// error says "PATH:LINE: why" when a line does not parse or `take` throws (its what()), and
// "PATH: cannot be read" when the file does not open.
Status read_json_lines(const std::filesystem::path& path,
                       const std::function<bool(const nlohmann::json&)>& take);

}  // namespace digfleet::app
