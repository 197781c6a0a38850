#pragma once
// Temporary folders with a scenario file and a stand-in model file for loader and runner tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../support/temp_dir.hpp"

namespace digfleet::scenarios::testing {

// A temporary folder for one test (tests/support/temp_dir.hpp) that files are written into.
class TempDir : public digfleet::testing_support::TempDir {
 public:
  TempDir() : digfleet::testing_support::TempDir("digfleet-scenarios-") {}
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto file = path() / name;
    std::ofstream(file) << text;
    return file;
  }
};

}  // namespace digfleet::scenarios::testing
