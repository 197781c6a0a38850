// Seeds OMPL once, before any planner exists, so that every test case is reproducible.
#include <gtest/gtest.h>

#include "digfleet/planner/path_planner.hpp"

int main(int argc, char** argv) {
  digfleet::planner::set_random_seed(7);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
