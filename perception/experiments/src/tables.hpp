#pragma once
// The experiments' tables (Markdown) and plots (PNG) from the finished runs' metrics, and
// OUT/results.json with every run's metrics.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_plan.hpp"

namespace digfleet::experiments {

Result<std::vector<std::filesystem::path>> write_tables(
    const ExperimentsConfig& config, const std::vector<RunSpec>& runs,
    const std::map<std::string, nlohmann::json>& results);

}  // namespace digfleet::experiments
