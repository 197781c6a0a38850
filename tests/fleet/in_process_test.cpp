// The in-process fleet over real DDS on one participant, stepped with simulated time.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "digfleet/fleet/endpoints.hpp"
#include "digfleet/fleet/in_process.hpp"
#include "digfleet/planner/sample_maps.hpp"

namespace digfleet::fleet {
namespace {

// "go there": the user stands at `from` and points at `to` (go_to cuts the ray at max_range).
FleetCommand go_to(const Vec2& from, const Vec2& to,
                   interpreter::Target target = {interpreter::TargetKind::kNearest, {}}) {
  FleetCommand c;
  c.command.action = "go_to";
  c.command.target = target;
  c.command.confidence = 0.9;
  const double range = std::hypot(to.x - from.x, to.y - from.y);
  c.command.parameters = {{"max_range", {true, range, "m", ""}}};
  c.user = {from.x, from.y, 0.0};
  c.pointing_yaw = std::atan2(to.y - from.y, to.x - from.x);
  return c;
}

FleetCommand stop_all() {
  FleetCommand c;
  c.command.action = "stop";
  c.command.target = {interpreter::TargetKind::kAll, {}};
  c.command.confidence = 1.0;
  return c;
}

int count(const std::vector<FleetEvent>& events, FleetEvent::Kind kind,
          const std::string& robot = "") {
  return static_cast<int>(std::count_if(events.begin(), events.end(), [&](const FleetEvent& e) {
    return e.kind == kind && (robot.empty() || e.robot_id == robot);
  }));
}

class InProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    InProcessFleetConfig config;
    config.dds.domain = 11;
    fleet = std::move(InProcessFleet::create(planner::open_hall_map(), config).value());
    ASSERT_TRUE(fleet->add_robot("r1", Pose2D{3, 3, 0}).ok());
    ASSERT_TRUE(fleet->add_robot("r2", Pose2D{3, 8, 0}).ok());
    fleet->step(0.05);  // states reach the coordinator
  }
  std::unique_ptr<InProcessFleet> fleet;
};

TEST_F(InProcess, CoordinatorSeesEveryRobotAfterOneStep) {
  const std::vector<RobotView> robots = fleet->coordinator().robots();
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_TRUE(robots[0].alive);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kRobotJoined), 2);
}

TEST_F(InProcess, NamedRobotReachesThePointedPlace) {
  ASSERT_TRUE(fleet->submit(go_to({3, 8}, {7, 8}, {interpreter::TargetKind::kNamed, "r2"})).ok());
  ASSERT_TRUE(fleet->run_until_idle(30.0));
  const RobotState r2 = fleet->robot_state("r2").value();
  EXPECT_NEAR(r2.pose.x, 7.0 - 0.0, 0.35);  // the ray stops where the footprint touches nothing
  EXPECT_NEAR(r2.pose.y, 8.0, 0.05);
  EXPECT_EQ(r2.task_state, TaskState::kDone);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kDone, "r2"), 1);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kAcknowledged, "r2"), 1);
  EXPECT_NEAR(fleet->robot_state("r1")->pose.x, 3.0, 1e-9);
}

TEST_F(InProcess, NearestFreeRobotWinsTheBid) {
  ASSERT_TRUE(fleet->submit(go_to({2, 3}, {6, 3})).ok());
  fleet->step(0.05);
  const std::vector<TaskView> tasks = fleet->tasks();
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].robot_id, "r1");
}

TEST_F(InProcess, PointedRobotIsAddressed) {
  // The user at (5, 12) points at r2 (3, 8); r1 (3, 3) is 0.24 rad off the ray, also in the cone.
  FleetCommand c = go_to({5, 12}, {3, 8}, {interpreter::TargetKind::kPointed, {}});
  c.command.parameters = {{"max_range", {true, 2.0, "m", ""}}};
  ASSERT_TRUE(fleet->submit(c).ok());
  fleet->step(0.05);
  ASSERT_EQ(fleet->tasks().size(), 1u);
  EXPECT_EQ(fleet->tasks()[0].robot_id, "r2");
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kAssigned, "r2"), 1);
}

TEST_F(InProcess, StopPreemptsEveryTaskBeforeTheCommandsOfTheSameStep) {
  ASSERT_TRUE(fleet->submit(go_to({3, 3}, {9, 3}, {interpreter::TargetKind::kNamed, "r1"})).ok());
  fleet->step(0.05);
  for (int i = 0; i < 20; ++i) fleet->step(0.05);
  ASSERT_TRUE(fleet->submit(go_to({3, 8}, {9, 8}, {interpreter::TargetKind::kNamed, "r2"})).ok());
  ASSERT_TRUE(fleet->submit(stop_all()).ok());  // written after, handled first
  fleet->step(0.05);
  const std::vector<FleetEvent>& events = fleet->events();
  auto first_stop = std::find_if(events.begin(), events.end(), [](const FleetEvent& e) {
    return e.kind == FleetEvent::Kind::kStopped;
  });
  auto r2_assigned = std::find_if(events.begin(), events.end(), [](const FleetEvent& e) {
    return e.kind == FleetEvent::Kind::kAssigned && e.robot_id == "r2";
  });
  ASSERT_NE(first_stop, events.end());
  ASSERT_NE(r2_assigned, events.end());
  EXPECT_LT(first_stop - events.begin(), r2_assigned - events.begin());
  for (int i = 0; i < 60; ++i) fleet->step(0.05);
  EXPECT_NEAR(fleet->robot_state("r1")->speed, 0.0, 1e-9);
  EXPECT_EQ(fleet->robot_state("r1")->task_state, TaskState::kStopped);
  EXPECT_LT(fleet->robot_state("r1")->pose.x, 8.0);
}

TEST_F(InProcess, LostRobotsTaskIsReassignedAndCompleted) {
  ASSERT_TRUE(fleet->submit(go_to({3, 3}, {12, 5}, {interpreter::TargetKind::kNamed, "r1"})).ok());
  for (int i = 0; i < 20; ++i) fleet->step(0.05);
  ASSERT_TRUE(fleet->remove_robot("r1").ok());
  fleet->step(0.05);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kRobotLost, "r1"), 1);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kReassigned, "r1"), 1);
  ASSERT_TRUE(fleet->run_until_idle(40.0));
  const std::vector<TaskView> tasks = fleet->tasks();
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].robot_id, "r2");
  EXPECT_EQ(tasks[0].state, TaskState::kDone);
  EXPECT_EQ(tasks[0].reassignments, 1);
  EXPECT_NEAR(fleet->robot_state("r2")->pose.x, 12.0, 0.4);
  EXPECT_NEAR(fleet->robot_state("r2")->pose.y, 5.0, 0.4);
}

TEST_F(InProcess, AllAddressesEveryRobotAndBothArrive) {
  FleetCommand c;
  c.command.action = "approach";
  c.command.target = {interpreter::TargetKind::kAll, {}};
  c.command.confidence = 0.9;
  c.command.parameters = {{"distance", {true, 1.5, "m", ""}}};
  c.user = {10, 5.5, std::numbers::pi};
  ASSERT_TRUE(fleet->submit(c).ok());
  ASSERT_TRUE(fleet->run_until_idle(40.0));
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kDone), 2);
  for (const RobotState& s : fleet->robot_states()) {
    EXPECT_NEAR(std::hypot(s.pose.x - 10.0, s.pose.y - 5.5), 1.5, 0.1) << s.robot_id;
  }
}

TEST_F(InProcess, UnknownActionAndUnknownRobotAreRejected) {
  FleetCommand dance = go_to({0, 0}, {1, 1});
  dance.command.action = "dance";
  ASSERT_TRUE(fleet->submit(dance).ok());
  ASSERT_TRUE(fleet->submit(go_to({3, 3}, {6, 3}, {interpreter::TargetKind::kNamed, "r9"})).ok());
  fleet->step(0.05);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kCommandRejected), 2);
  EXPECT_TRUE(fleet->tasks().empty());
}

TEST_F(InProcess, MalformedAndStaleMessagesAreRejectedAndTheFleetKeepsWorking) {
  FleetWriter intruder(fleet->participant());
  RobotState nan_state = fleet->robot_state("r1").value();
  nan_state.seq += 1000;
  nan_state.pose.x = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(intruder.write(nan_state).ok());
  RobotState stale = fleet->robot_state("r2").value();
  stale.seq = 0;  // older than what r2 sent
  ASSERT_TRUE(intruder.write(stale).ok());
  TaskStatus ghost;
  ghost.robot_id = "r7";
  ghost.seq = 1;
  ghost.task_id = "t99";
  ghost.state = TaskState::kDone;
  ASSERT_TRUE(intruder.write(ghost).ok());
  FleetCommand nan_command = go_to({3, 3}, {6, 3});
  nan_command.user.yaw = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(intruder.write(nan_command).ok());
  fleet->coordinator().step(fleet->time_s());  // before the agents write newer states
  EXPECT_EQ(fleet->coordinator().stats().rejected_messages, 4u);
  EXPECT_EQ(count(fleet->events(), FleetEvent::Kind::kMessageRejected), 4);
  EXPECT_NEAR(fleet->coordinator().robot("r1")->state.pose.x, 3.0, 1e-9);  // the NaN was not taken
  ASSERT_TRUE(fleet->submit(go_to({3, 3}, {6, 3}, {interpreter::TargetKind::kNamed, "r1"})).ok());
  ASSERT_TRUE(fleet->run_until_idle(30.0));
  EXPECT_EQ(fleet->tasks().back().state, TaskState::kDone);
}

TEST_F(InProcess, AgentRejectsAStaleAssignment) {
  ASSERT_TRUE(fleet->submit(go_to({3, 3}, {6, 3}, {interpreter::TargetKind::kNamed, "r1"})).ok());
  fleet->step(0.05);
  fleet->step(0.05);  // r1 took assignment 1
  FleetWriter intruder(fleet->participant());
  Assignment old;
  old.robot_id = "r1";
  old.seq = 0;
  old.task_id = "forged";
  old.action = "go_to";
  ASSERT_TRUE(intruder.write(old).ok());
  fleet->step(0.05);
  EXPECT_EQ(fleet->agent("r1")->stats().rejected_messages, 1u);
  EXPECT_NE(fleet->robot_state("r1")->task_id, "forged");
}

TEST_F(InProcess, BlockedRobotIsReplannedThenFailed) {
  InProcessFleetConfig config;
  config.dds.domain = 11;
  config.coordinator.max_replans = 2;
  auto created = InProcessFleet::create(planner::open_hall_map(), config);
  ASSERT_TRUE(created.ok()) << created.error().message;
  auto blocked_fleet = std::move(created.value());
  auto drive = std::make_unique<KinematicDrive>(Pose2D{3, 3, 0});
  drive->set_blocked(true);
  ASSERT_TRUE(blocked_fleet->add_robot("r1", std::move(drive)).ok());
  blocked_fleet->step(0.05);
  ASSERT_TRUE(
      blocked_fleet->submit(go_to({3, 3}, {8, 3}, {interpreter::TargetKind::kNamed, "r1"})).ok());
  ASSERT_TRUE(blocked_fleet->run_until_idle(10.0));
  EXPECT_EQ(count(blocked_fleet->events(), FleetEvent::Kind::kBlocked), 3);
  EXPECT_EQ(blocked_fleet->tasks()[0].state, TaskState::kFailed);
  EXPECT_EQ(blocked_fleet->tasks()[0].replans, 2);
}

TEST_F(InProcess, RobotStatesArePublishedAtTwentyHertz) {
  auto monitor = std::move(FleetMonitor::create(fleet->participant()).value());
  for (int i = 0; i < 20; ++i) fleet->step(0.05);  // 1 s of simulated time
  const std::vector<RobotState> states = monitor->take_states();
  const auto r1 = std::count_if(states.begin(), states.end(),
                                [](const RobotState& s) { return s.robot_id == "r1"; });
  EXPECT_EQ(r1, 1);  // keep-last 1 per robot on the reader: only the newest remains
  EXPECT_EQ(fleet->agent("r1")->stats().states, 21u);  // one per 0.05 s step, plus the first
}

}  // namespace
}  // namespace digfleet::fleet
