// The contract every Drive implementation meets: idle at its start, reaches the end of a path,
// stops when told, holds on an empty path.

#include <gtest/gtest.h>

#include <cmath>

#include "digfleet/fleet/drive.hpp"
#include "digfleet/fleet_sim/sim_drive.hpp"
#include "digfleet/planner/sample_maps.hpp"
#include "digfleet/planner/timing.hpp"

namespace digfleet::fleet {
namespace {

struct KinematicRig {
  std::unique_ptr<Drive> drive;
  explicit KinematicRig(const Pose2D& start) : drive(std::make_unique<KinematicDrive>(start)) {}
  void advance(double dt) { drive->update(dt); }
};

struct SimRig {
  sim2d::World world;
  std::unique_ptr<Drive> drive;
  explicit SimRig(const Pose2D& start)
      : world(sim2d::World::create(planner::corridor_map()).value()) {
    const sim2d::RobotId id = world.add_robot("r1", start).value();
    drive = std::move(SimDrive::create(world, id).value());
  }
  void advance(double dt) {
    drive->update(dt);
    world.step_for(dt);
  }
};

template <typename Rig>
class DriveContract : public ::testing::Test {
 protected:
  const Pose2D start{1.0, 3.0, 0.0};
  Rig rig{start};
  TimedPath straight(double length) {
    return planner::time_path({start, {start.x + length, start.y, 0.0}});
  }
  // Advances in 1/60 s steps until `done` or `max_s` of simulated time.
  template <typename Pred>
  void run(double max_s, Pred done) {
    for (double t = 0.0; t < max_s && !done(); t += 1.0 / 60.0) rig.advance(1.0 / 60.0);
  }
};

using Rigs = ::testing::Types<KinematicRig, SimRig>;
TYPED_TEST_SUITE(DriveContract, Rigs);

TYPED_TEST(DriveContract, IsIdleAtItsStartPose) {
  const DriveState s = this->rig.drive->state();
  EXPECT_EQ(s.status, DriveState::Status::kIdle);
  EXPECT_NEAR(s.pose.x, 1.0, 1e-6);
  EXPECT_NEAR(s.pose.y, 3.0, 1e-6);
}

TYPED_TEST(DriveContract, ReachesTheEndOfAStraightPath) {
  this->rig.drive->set_path(this->straight(3.0));
  this->run(20.0, [&] { return this->rig.drive->state().status == DriveState::Status::kReached; });
  const DriveState s = this->rig.drive->state();
  EXPECT_EQ(s.status, DriveState::Status::kReached);
  EXPECT_NEAR(s.pose.x, 4.0, 0.1);  // m, within the controller's goal tolerance plus braking
  EXPECT_NEAR(s.pose.y, 3.0, 0.1);
  EXPECT_NEAR(s.progress, 1.0, 1e-9);
}

TYPED_TEST(DriveContract, StopsWhenToldAndStaysShortOfTheGoal) {
  this->rig.drive->set_path(this->straight(4.0));
  this->run(1.5, [] { return false; });
  this->rig.drive->stop();
  this->run(5.0, [&] { return false; });
  const DriveState s = this->rig.drive->state();
  EXPECT_EQ(s.status, DriveState::Status::kStopped);
  EXPECT_NEAR(s.speed, 0.0, 0.02);
  EXPECT_LT(s.pose.x, 4.5);
}

TYPED_TEST(DriveContract, EmptyPathHoldsTheRobot) {
  this->rig.drive->set_path(TimedPath{});
  this->run(1.0, [] { return false; });
  const DriveState s = this->rig.drive->state();
  EXPECT_EQ(s.status, DriveState::Status::kIdle);
  EXPECT_NEAR(s.pose.x, 1.0, 1e-3);
}

TYPED_TEST(DriveContract, ReportsItsFootprintAndSpeed) {
  EXPECT_GT(this->rig.drive->footprint_radius(), 0.0);
  EXPECT_GT(this->rig.drive->max_speed(), 0.0);
}

}  // namespace
}  // namespace digfleet::fleet
