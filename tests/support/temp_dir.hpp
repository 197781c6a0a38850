#pragma once
// A temporary folder for one test: named after the test, the process (two suites run at once,
// `make test` beside `make asan`, stay out of each other's folders) and a count of the folders the
// process made (one test may hold several), emptied when made, removed with the object.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <string>

namespace digfleet::testing_support {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "digfleet-") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // Parameterized names hold '/' ("Suite/Test/Param"): one folder, not nested ones that would
    // outlive the test.
    static std::atomic<int> made{0};
    std::string name = prefix + info->test_suite_name() + "-" + info->name() + "-" +
                       std::to_string(::getpid()) + "-" + std::to_string(made++);
    std::replace(name.begin(), name.end(), '/', '_');
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace digfleet::testing_support
