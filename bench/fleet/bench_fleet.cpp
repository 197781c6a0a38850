// bench_fleet: prints the fleet's timings (see fleet/README.md for the measured numbers).
//   bench_fleet            all measurements (spawns itself as the coordinator process)
//   bench_fleet --serve D  internal: a coordinator process on domain D for 30 s

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "digfleet/fleet/endpoints.hpp"
#include "digfleet/fleet/in_process.hpp"
#include "digfleet/fleet_sim/node.hpp"
#include "digfleet/planner/sample_maps.hpp"

extern char** environ;
using namespace digfleet;
using namespace digfleet::fleet;
using Clock = std::chrono::steady_clock;

namespace {

std::string robot_name(int i) {
  std::string s = "r";  // appended, not concatenated: GCC 12's -Wrestrict false positive
  s += std::to_string(i);
  return s;
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

FleetCommand go_to(const std::string& robot, const Pose2D& from, double dx, std::uint32_t seq) {
  FleetCommand c;
  c.command.action = "go_to";
  c.command.target = {interpreter::TargetKind::kNamed, robot};
  c.command.confidence = 0.9;
  c.command.parameters = {{"max_range", {true, std::abs(dx), "m", ""}}};
  c.source_user = "bench";
  c.seq = seq;
  c.user = from;
  c.pointing_yaw = dx >= 0 ? 0.0 : M_PI;
  return c;
}

// Command written -> assignment for the robot taken by a monitor, `n` times.
std::vector<double> latencies(FleetWriter& writer, FleetMonitor& monitor, const std::string& robot,
                              const Pose2D& at, int n, const std::function<void()>& pump) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    (void)monitor.take_assignments();
    const auto t0 = Clock::now();
    (void)writer.write(go_to(robot, at, (i % 2 ? -1.0 : 1.0), 100 + static_cast<std::uint32_t>(i)));
    bool got = false;
    while (!got && ms_since(t0) < 2000.0) {
      pump();
      for (const Assignment& a : monitor.take_assignments()) got = got || a.robot_id == robot;
      if (!got) monitor.wait(0.0005);
    }
    if (got) out.push_back(ms_since(t0));
  }
  return out;
}

int serve(std::uint32_t domain) {
  CoordinatorNodeOptions options;
  options.dds.domain = domain;
  options.dds.partition = "bench";
  options.duration_s = 30.0;
  options.rate_hz = 1000.0;
  return run_coordinator_node(options, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--serve") return serve(static_cast<std::uint32_t>(std::stoi(argv[2])));
  const Pose2D at{5, 5, 0};

  // 1. One process: the InProcessFleet's participant, coordinator stepped as fast as possible.
  {
    auto fleet = std::move(InProcessFleet::create(planner::open_hall_map()).value());
    (void)fleet->add_robot("r1", at);
    fleet->step(0.05);
    FleetWriter writer(fleet->participant());
    auto monitor = std::move(FleetMonitor::create(fleet->participant()).value());
    double t = fleet->time_s();
    const std::vector<double> l = latencies(writer, *monitor, "r1", at, 200, [&] {
      t += 1e-4;
      fleet->coordinator().step(t);
    });
    std::printf("in-process command->assignment: n=%zu p50=%.3f ms p99=%.3f ms\n", l.size(), percentile(l, 0.5),
                percentile(l, 0.99));
  }

  // 2. Planner + allocation for 10 robots: one 'nearest' command each, in one coordinator step.
  {
    auto fleet = std::move(InProcessFleet::create(planner::open_hall_map()).value());
    for (int i = 0; i < 10; ++i) (void)fleet->add_robot(robot_name(i), Pose2D{3, 2.5 + 2.5 * i, 0});
    fleet->step(0.05);
    for (int i = 0; i < 10; ++i) {
      FleetCommand c = go_to("", {3, 2.5 + 2.5 * i, 0}, 20.0, 0);
      c.command.target = {interpreter::TargetKind::kNearest, {}};
      (void)fleet->submit(c);
    }
    const auto t0 = Clock::now();
    fleet->coordinator().step(fleet->time_s() + 0.001);
    std::printf("10 robots, 10 commands: bids + planning + schedule in %.1f ms (%zu assigned)\n", ms_since(t0),
                static_cast<size_t>(std::count_if(fleet->events().begin(), fleet->events().end(), [](const FleetEvent& e) {
                  return e.kind == FleetEvent::Kind::kAssigned;
                })));
  }

  // 3. Coordinator round against fleet size: N agents publishing state at 10 Hz (one round =
  //    0.1 s of states), time of the coordinator's step that reads them.
  for (int n : {10, 50, 100, 200, 400}) {
    InProcessFleetConfig config;
    config.agent.state_period_s = 0.1;
    auto fleet = std::move(InProcessFleet::create(planner::open_hall_map(), config).value());
    for (int i = 0; i < n; ++i) (void)fleet->add_robot(robot_name(i), Pose2D{1.0 + (i % 28), 1.0 + (i / 28) * 1.0, 0});
    std::vector<double> rounds;
    for (int k = 0; k < 20; ++k) {
      for (int i = 0; i < n; ++i) fleet->agent(robot_name(i))->step(0.1 * (k + 1));
      const auto t0 = Clock::now();
      fleet->coordinator().step(0.1 * (k + 1));
      rounds.push_back(ms_since(t0));
    }
    std::printf("%d robots at 10 Hz: coordinator round p50=%.3f ms p99=%.3f ms\n", n, percentile(rounds, 0.5),
                percentile(rounds, 0.99));
  }

  // 4. Two processes: this process runs the robot agent, a child runs the coordinator.
  {
    const std::uint32_t domain = 200;
    std::string self = "/proc/self/exe", dom = std::to_string(domain);
    char arg1[] = "--serve";
    std::vector<char*> args = {self.data(), arg1, dom.data(), nullptr};
    pid_t pid = -1;
    posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, args.data(), environ);
    DdsConfig dds;
    dds.domain = domain;
    dds.partition = "bench";
    auto participant = std::move(Participant::create(dds).value());
    auto agent = std::move(RobotAgent::create(participant, std::make_unique<KinematicDrive>(at),
                                              AgentConfig{.robot_id = "r1"})
                               .value());
    FleetWriter writer(participant);
    auto monitor = std::move(FleetMonitor::create(participant).value());
    FleetCommand ping;
    ping.command.action = "ping";
    ping.source_user = "bench";
    (void)writer.write(ping);
    const auto t0 = Clock::now();
    while (writer.command_readers() < 1 && ms_since(t0) < 10000.0) {
      agent->step(ms_since(t0) / 1000.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (int i = 0; i < 100; ++i) {  // the coordinator hears r1
      agent->step(ms_since(t0) / 1000.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const std::vector<double> l = latencies(writer, *monitor, "r1", agent->state().pose, 200,
                                            [&] { agent->step(ms_since(t0) / 1000.0); });
    std::printf("two processes command->assignment: n=%zu p50=%.3f ms p99=%.3f ms\n", l.size(), percentile(l, 0.5),
                percentile(l, 0.99));
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  return 0;
}
