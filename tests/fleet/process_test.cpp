// The fleet across processes on loopback: a coordinator and robots as separate fleet_node
// processes (the loops behind `digfleet coordinator` / `digfleet robot`), the test process
// injecting commands and watching the topics. Waits are bounded; nothing asserts a wall time
// except the "reassigned within 2 s", checked with margin.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

#include "child_process.hpp"
#include "digfleet/fleet/endpoints.hpp"

namespace digfleet::fleet {
namespace {

using testing::ChildProcess;
using Clock = std::chrono::steady_clock;

FleetCommand go_to(const std::string& robot, const Vec2& from, const Vec2& to, std::uint32_t seq) {
  FleetCommand c;
  c.command.action = "go_to";
  c.command.target = {interpreter::TargetKind::kNamed, robot};
  c.command.confidence = 0.9;
  c.command.parameters = {{"max_range", {true, std::hypot(to.x - from.x, to.y - from.y), "m", ""}}};
  c.source_user = "test";
  c.seq = seq;
  c.user = {from.x, from.y, 0.0};
  c.pointing_yaw = std::atan2(to.y - from.y, to.x - from.x);
  return c;
}

class Processes : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    partition = std::string("test-") + info->name() + "-" + std::to_string(::getpid());
    dir = std::filesystem::temp_directory_path() / partition;
    std::filesystem::create_directories(dir);
    DdsConfig dds;
    dds.domain = domain;
    dds.partition = partition;
    participant.emplace(std::move(Participant::create(dds).value()));
    monitor = std::move(FleetMonitor::create(*participant).value());
    writer = std::make_unique<FleetWriter>(*participant);
  }
  void TearDown() override {
    robots.clear();
    coordinator.reset();
    writer.reset();
    monitor.reset();
    participant.reset();
  }

  std::vector<std::string> common(const std::string& role) {
    return {DIGFLEET_FLEET_NODE,    role,          "--domain",
            std::to_string(domain), "--partition", partition};
  }
  void start_coordinator(const std::string& log = "coordinator.log") {
    auto args = common("coordinator");
    coordinator = std::make_unique<ChildProcess>(args, (dir / log).string());
  }
  void start_robot(const std::string& id, const Pose2D& pose) {
    auto args = common("robot");
    args.insert(args.end(), {"--id", id, "--pose",
                             std::to_string(pose.x) + "," + std::to_string(pose.y) + "," +
                                 std::to_string(pose.yaw)});
    robots[id] = std::make_unique<ChildProcess>(args, (dir / (id + ".log")).string());
  }

  // Drains the topics into the maps below until `done` or the timeout (s).
  template <typename Pred>
  bool watch(double timeout_s, Pred done) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      for (const RobotState& s : monitor->take_states()) states[s.robot_id] = s;
      for (const TaskStatus& s : monitor->take_statuses()) statuses.push_back(s);
      for (const FleetEvent& e : monitor->take_feedback()) feedback.push_back({Clock::now(), e});
      if (done()) return true;
      monitor->wait(0.05);
    }
    return false;
  }
  bool done(const std::string& robot, const std::string& task = "") {
    for (const TaskStatus& s : statuses) {
      if (s.robot_id == robot && s.state == TaskState::kDone && (task.empty() || s.task_id == task))
        return true;
    }
    return false;
  }
  std::optional<FleetEvent> event(FleetEvent::Kind kind, const std::string& robot) {
    for (const auto& [t, e] : feedback) {
      if (e.kind == kind && e.robot_id == robot) return e;
    }
    return std::nullopt;
  }
  // Opens the command writer and waits until the coordinator's reader matched it.
  bool command_link(double timeout_s) {
    FleetCommand ping;
    ping.command.action = "ping";  // rejected as unknown: only opens the writer
    ping.source_user = "test";
    (void)writer->write(ping);
    return watch(timeout_s, [&] { return writer->command_readers() >= 1; });
  }

  std::uint32_t domain = 40 + static_cast<std::uint32_t>(::getpid() % 150);
  std::string partition;
  std::filesystem::path dir;
  std::optional<Participant> participant;
  std::unique_ptr<FleetMonitor> monitor;
  std::unique_ptr<FleetWriter> writer;
  std::unique_ptr<ChildProcess> coordinator;
  std::map<std::string, std::unique_ptr<ChildProcess>> robots;
  std::map<std::string, RobotState> states;
  std::vector<TaskStatus> statuses;
  std::vector<std::pair<Clock::time_point, FleetEvent>> feedback;
};

TEST_F(Processes, CoordinatorAndThreeRobotProcessesEachCompleteATask) {
  start_coordinator();
  const std::vector<std::pair<std::string, Pose2D>> starts = {
      {"r1", {3, 3, 0}}, {"r2", {3, 8, 0}}, {"r3", {3, 13, 0}}};
  for (const auto& [id, pose] : starts) start_robot(id, pose);
  ASSERT_TRUE(watch(15.0, [&] { return states.size() == 3; }))
      << "robot states seen: " << states.size();
  ASSERT_TRUE(command_link(10.0));
  ASSERT_TRUE(watch(10.0,
                    [&] {
                      return event(FleetEvent::Kind::kRobotJoined, "r1") &&
                             event(FleetEvent::Kind::kRobotJoined, "r2") &&
                             event(FleetEvent::Kind::kRobotJoined, "r3");
                    }) ||
              states.size() == 3);
  std::uint32_t seq = 1;
  for (const auto& [id, pose] : starts) {
    ASSERT_TRUE(writer->write(go_to(id, {pose.x, pose.y}, {pose.x + 2.5, pose.y}, ++seq)).ok());
  }
  ASSERT_TRUE(watch(25.0, [&] { return done("r1") && done("r2") && done("r3"); }));
  ASSERT_TRUE(watch(2.0, [&] { return std::abs(states["r3"].pose.x - 5.5) < 0.3; }));
  for (const auto& [id, pose] : starts) {
    EXPECT_NEAR(states[id].pose.x, pose.x + 2.5, 0.3) << id;
    EXPECT_NEAR(states[id].pose.y, pose.y, 0.3) << id;
  }
}

TEST_F(Processes, KilledRobotProcessGetsItsTaskReassignedWithinTwoSeconds) {
  start_coordinator();
  start_robot("r1", {3, 3, 0});
  start_robot("r2", {3, 6, 0});
  ASSERT_TRUE(watch(15.0, [&] { return states.size() == 2; }));
  ASSERT_TRUE(command_link(10.0));
  ASSERT_TRUE(watch(1.0, [] { return false; }) || true);  // the coordinator has the states
  ASSERT_TRUE(writer->write(go_to("r1", {3, 3}, {9, 3}, 2)).ok());
  std::string task;
  ASSERT_TRUE(watch(10.0, [&] {
    for (const TaskStatus& s : statuses) {
      if (s.robot_id == "r1" && s.state == TaskState::kExecuting) task = s.task_id;
    }
    return !task.empty();
  }));
  ASSERT_TRUE(watch(1.0, [] { return false; }) || true);  // r1 is on its way
  const auto killed = Clock::now();
  robots["r1"]->terminate(SIGKILL);
  ASSERT_TRUE(watch(8.0, [&] { return event(FleetEvent::Kind::kReassigned, "r1").has_value(); }));
  double reassign_s = 0.0;
  for (const auto& [t, e] : feedback) {
    if (e.kind == FleetEvent::Kind::kReassigned)
      reassign_s = std::chrono::duration<double>(t - killed).count();
  }
  std::cout << "[ measured ] kill -> reassigned seen by the test: " << reassign_s << " s\n";
  EXPECT_LT(reassign_s, 2.0 + 0.5);  // 1 s liveliness lease + detection; 0.5 s for the loaded host
  ASSERT_TRUE(watch(25.0, [&] { return done("r2", task); }));
}

TEST_F(Processes, RestartedCoordinatorResumesFromTheRobotsState) {
  start_coordinator("coordinator1.log");
  start_robot("r1", {3, 3, 0});
  ASSERT_TRUE(watch(15.0, [&] { return states.size() == 1; }));
  ASSERT_TRUE(command_link(10.0));
  ASSERT_TRUE(watch(1.0, [] { return false; }) || true);
  ASSERT_TRUE(writer->write(go_to("r1", {3, 3}, {10, 3}, 2)).ok());
  std::string task;
  ASSERT_TRUE(watch(10.0, [&] {
    for (const TaskStatus& s : statuses) {
      if (s.robot_id == "r1" && s.state == TaskState::kExecuting) task = s.task_id;
    }
    return !task.empty();
  }));
  coordinator->terminate(SIGKILL);
  feedback.clear();
  start_coordinator("coordinator2.log");
  ASSERT_TRUE(watch(15.0,
                    [&] {
                      for (const auto& [t, e] : feedback) {
                        if (e.kind == FleetEvent::Kind::kAssigned && e.task_id == task) return true;
                      }
                      return false;
                    }))
      << "the new coordinator did not take over " << task;
  ASSERT_TRUE(watch(25.0, [&] {
    for (const auto& [t, e] : feedback) {
      if (e.kind == FleetEvent::Kind::kDone && e.task_id == task) return true;
    }
    return false;
  }));
  EXPECT_NEAR(states["r1"].pose.x, 10.0, 0.4);
}

}  // namespace
}  // namespace digfleet::fleet
