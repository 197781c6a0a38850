// sim2d throughput: simulated seconds per wall-clock second, headless (cameras off), for 1, 10
// and 50 robots each tracking its own path with the regulated pure pursuit controller among
// walking people; and the cost of one rendered 640x480 robot-camera frame. Run:
// build/bench/sim2d/bench_sim2d

#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "digfleet/sim2d/camera.hpp"
#include "digfleet/sim2d/controller.hpp"
#include "digfleet/sim2d/world.hpp"

namespace {

using namespace digfleet;

// "r" + std::to_string(i) trips GCC 12's -Wrestrict false positive; append instead.
std::string numbered(const char* prefix, int i) {
  std::string name = prefix;
  name += std::to_string(i);
  return name;
}
using namespace digfleet::sim2d;

// An 80 x 45 m hall with shelving islands at the ends of the lanes and pillars.
MapDescription hall() {
  MapDescription map;
  map.name = "bench-hall";
  map.min_corner = {0, 0};
  map.max_corner = {80, 45};
  for (int i = 0; i < 4; ++i) {
    map.walls.push_back({"", {10.0 + 18.0 * i, 44.0}, {20.0 + 18.0 * i, 44.0}, 0.2});
    map.circles.push_back({"", {5.0 + 20.0 * i, 43.0}, 0.3});
  }
  map.polygons.push_back({"dock", {{70, 42}, {78, 42}, {78, 44}, {70, 44}}});
  return map;
}

// Robot i drives a gently weaving lane at y = 1 + 0.8 i, 76 m long.
TimedPath lane(int i) {
  TimedPath path;
  path.robot_id = numbered("r", i);
  const double y0 = 1.0 + 0.8 * i;
  double t = 0.0;
  for (int k = 0; k <= 760; ++k) {
    const double x = 2.0 + 0.1 * k;
    const double y = y0 + 0.15 * std::sin(0.5 * x);
    path.points.push_back({{x, y, std::atan(0.075 * std::cos(0.5 * x))}, t, 0.9});
    t += 0.1 / 0.9;
  }
  return path;
}

void BM_Headless(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  World world = std::move(World::create(hall()).value());
  std::vector<RobotId> ids;
  std::vector<PathFollower> followers;
  for (int i = 0; i < robots; ++i) {
    const TimedPath path = lane(i);
    const Result<RobotId> id = world.add_robot(path.robot_id, path.points.front().pose, {});
    if (!id) {
      state.SkipWithError(id.error().message.c_str());
      return;
    }
    ids.push_back(*id);
    followers.emplace_back();
    followers.back().set_path(path);
  }
  for (int p = 0; p < 5; ++p) {
    PersonSpec person;
    person.name = numbered("p", p);
    person.start = {10.0 + 14.0 * p, 42.0, 0.0};
    person.route = {{{12.0 + 14.0 * p, 42.0}, 1.2, 0.5, std::nullopt},
                    {{10.0 + 14.0 * p, 42.0}, 1.2, 0.5, std::nullopt}};
    person.loop = true;
    if (!world.add_person(person)) state.SkipWithError("person");
  }
  const double dt = world.config().time_step_s;
  double simulated = 0.0;
  for (auto _ : state) {
    for (int step = 0; step < 60; ++step) {  // one simulated second
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const RobotState s = world.robot(ids[i]).value();
        const VelocityCommand c = followers[i].update(
            s.pose, s.speed, dt, world.obstacle_distance({s.pose.x, s.pose.y}, 2.0));
        benchmark::DoNotOptimize(world.set_velocity(ids[i], c.speed, c.turn_rate).ok());
      }
      world.step();
    }
    simulated += 1.0;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["collisions"] = static_cast<double>(world.collisions().size());
}
// 60 iterations of one simulated second: the robots are driving their lanes all along.
BENCHMARK(BM_Headless)
    ->Arg(1)
    ->Arg(10)
    ->Arg(50)
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One 640x480 frame of a robot camera with a person gesturing 8 m ahead (default clean
// conditions, corridor scene; the background is cast once, before timing).
void BM_CameraFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  MapDescription map;
  map.min_corner = {0, 0};
  map.max_corner = {30, 10};
  World world = std::move(World::create(map).value());
  const RobotId robot = world.add_robot("r1", {2.0, 5.0, 0.0}, {}).value();
  PersonSpec person;
  person.name = "ann";
  person.start = {10.0, 5.5, M_PI};
  person.gestures = {{0.0, synth::Gesture::kBeckoning}};
  if (!world.add_person(person)) state.SkipWithError("person");
  RobotCameraConfig config;
  config.environment = static_cast<synth::Environment>(state.range(0));
  RobotCamera camera(robot, config);
  benchmark::DoNotOptimize(camera.render_now(world).ok());
  int frames = 0;
  for (auto _ : state) {
    world.step_for(1.0 / 15.0);
    Result<CameraFrame> frame = camera.render_now(world);
    benchmark::DoNotOptimize(frame.ok());
    ++frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CameraFrame)
    ->Arg(static_cast<int>(synth::Environment::kCorridor))
    ->Arg(static_cast<int>(synth::Environment::kStreet))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
