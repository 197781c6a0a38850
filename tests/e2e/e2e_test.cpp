// The whole chain on one short library scenario: rendered robot-camera frames, the shipped
// DiG-Net with the cnn person detector, the segmenter and grammar, the fleet driver, the planner
// and the Box2D world, with the fleet over DDS (the default: coordinator and robot agents on one
// loopback participant with a partition of its own). Skipped until models/dignet.pt is shipped.

#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <iostream>

#include "digfleet/scenarios/runner.hpp"

namespace digfleet::scenarios {
namespace {

TEST(EndToEnd, WarehouseStopRunsEveryStageThroughTheShippedModel) {
  if (!std::filesystem::exists(default_model_file())) {
    GTEST_SKIP() << "the shipped model " << default_model_file() << " is not there yet";
  }
  Result<Scenario> s = load_scenario(std::filesystem::path(DIGFLEET_SCENARIO_LIBRARY_DIR) /
                                     "warehouse_stop_at_25m.yaml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::clock_t cpu = std::clock();
  RunOptions options;
  options.dds_fleet.domain = 38;  // the scenario tests' fleets use 37
  Result<RunResult> r = run_scenario(*s, std::move(options));
  ASSERT_TRUE(r.ok()) << r.error().message;
  const double cpu_s = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  std::cout << "windows " << r->windows << ", frames " << r->frames_rendered << ", CPU "
            << cpu_s / r->summary.sim_time_s << " s per simulated second\n"
            << result_to_json(*r, false).substr(0, 2000) << '\n';
  // Every stage ran on real data: frames rendered, windows recognized by the shipped model. Whether
  // the gestures were recognized correctly is the model's accuracy, measured by `digfleet eval` and
  // `digfleet evaluate` and reported in models/dignet.json; the chain after perception is checked
  // to its expected outcome by the scenario tests.
  EXPECT_GT(r->frames_rendered, 0);
  EXPECT_GT(r->windows, 0);
  std::cout << "outcome: " << (r->summary.success ? "success" : "failed") << '\n';
  for (const auto& f : r->failed_checks) std::cout << "  " << f << '\n';
  // The commands were addressed by the DDS coordinator.
  const bool joined = std::any_of(r->timeline.begin(), r->timeline.end(), [](const auto& e) {
    return e.kind == "fleet" && e.text.rfind("robot-joined", 0) == 0;
  });
  EXPECT_TRUE(joined);
}

}  // namespace
}  // namespace digfleet::scenarios
