#pragma once
// Line charts of accuracy against a quantity, as PNG files (OpenCV drawing): one line per series,
// with error bars where a series has a spread.

#include <filesystem>
#include <string>
#include <vector>

namespace digfleet::experiments {

struct ChartSeries {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;       // in [0, 1]
  std::vector<double> spread;  // +- around y (empty: none)
};

struct ChartOptions {
  std::string title;
  std::string x_label;
  bool log_x = false;  // for counts spanning orders of magnitude
};

// Writes the chart; false when the file cannot be written.
bool draw_line_chart(const std::vector<ChartSeries>& series, const ChartOptions& options,
                     const std::filesystem::path& file);

}  // namespace digfleet::experiments
