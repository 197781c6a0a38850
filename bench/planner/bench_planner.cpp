// Planner benchmark: for each planner and map, planning time (median, p95), success rate and path
// length against a near-optimal any-angle grid search (Lazy Theta* on a 0.1 m grid at the same
// footprint clearance); then deconfliction time for fleets of 10 and 50 robots.
// Run: build/bench/planner/bench_planner   (counters: *_ms, success, length_ratio)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "digfleet/core/rng.hpp"
#include "digfleet/planner/fleet_plan.hpp"
#include "digfleet/planner/path_planner.hpp"
#include "digfleet/planner/sample_maps.hpp"

namespace {

using namespace digfleet;
using namespace digfleet::planner;

constexpr double kRadius = 0.3;  // m, footprint
constexpr double kGrid = 0.1;    // m, reference grid resolution (the geometry's default)
constexpr int kQueries = 20;

struct Query {
  Pose2D start;
  Pose2D goal;
  double optimum = 0.0;  // m
};

struct Scene {
  std::string name;
  std::shared_ptr<const MapGeometry> map;
  std::vector<Query> queries;
};

// Lazy Theta* (Nash et al. 2010) on the grid nodes with clearance >= kRadius: any-angle paths
// whose length is within a fraction of a percent of the true shortest path in practice.
double grid_optimum(const MapGeometry& map, Vec2 a, Vec2 b) {
  const Vec2 lo = map.min_corner();
  const int nx = static_cast<int>(std::ceil((map.max_corner().x - lo.x) / kGrid)) + 1;
  const int ny = static_cast<int>(std::ceil((map.max_corner().y - lo.y) / kGrid)) + 1;
  auto pos = [&](int k) { return Vec2{lo.x + (k % nx) * kGrid, lo.y + (k / nx) * kGrid}; };
  auto index = [&](Vec2 p) {
    return static_cast<int>(std::lround((p.y - lo.y) / kGrid)) * nx +
           static_cast<int>(std::lround((p.x - lo.x) / kGrid));
  };
  auto dist = [&](int i, int j) {
    const Vec2 p = pos(i), q = pos(j);
    return std::hypot(p.x - q.x, p.y - q.y);
  };
  const int n = nx * ny;
  std::vector<char> free(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) free[static_cast<size_t>(k)] = map.is_free(pos(k), kRadius);
  const int s = index(a), t = index(b);
  std::vector<double> g(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  std::vector<char> closed(static_cast<size_t>(n), 0);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  g[static_cast<size_t>(s)] = 0.0;
  parent[static_cast<size_t>(s)] = s;
  open.push({dist(s, t), s});
  auto neighbours = [&](int k, auto&& visit) {
    const int x = k % nx, y = k / nx;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx, v = y + dy;
        if ((dx || dy) && u >= 0 && v >= 0 && u < nx && v < ny &&
            free[static_cast<size_t>(v * nx + u)]) {
          visit(v * nx + u);
        }
      }
    }
  };
  while (!open.empty()) {
    const int k = open.top().second;
    open.pop();
    if (closed[static_cast<size_t>(k)]) continue;
    const int p = parent[static_cast<size_t>(k)];
    if (!map.segment_free(pos(p), pos(k), kRadius)) {
      // Lazy: the parent is not visible after all; take the best closed neighbour.
      g[static_cast<size_t>(k)] = std::numeric_limits<double>::infinity();
      neighbours(k, [&](int j) {
        if (closed[static_cast<size_t>(j)] &&
            g[static_cast<size_t>(j)] + dist(j, k) < g[static_cast<size_t>(k)]) {
          g[static_cast<size_t>(k)] = g[static_cast<size_t>(j)] + dist(j, k);
          parent[static_cast<size_t>(k)] = j;
        }
      });
    }
    closed[static_cast<size_t>(k)] = 1;
    if (k == t) return g[static_cast<size_t>(k)];
    const int pk = parent[static_cast<size_t>(k)];
    neighbours(k, [&](int j) {
      if (closed[static_cast<size_t>(j)]) return;
      const double ng = g[static_cast<size_t>(pk)] + dist(pk, j);
      if (ng < g[static_cast<size_t>(j)]) {
        g[static_cast<size_t>(j)] = ng;
        parent[static_cast<size_t>(j)] = pk;
        open.push({ng + dist(j, t), j});
      }
    });
  }
  return std::numeric_limits<double>::infinity();
}

// Random start/goal pairs on grid nodes, free, connected, and not in straight sight of each other
// (so that every query needs a search).
std::vector<Query> make_queries(const MapGeometry& map, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Query> out;
  auto node = [&]() {
    const Vec2 lo = map.min_corner(), hi = map.max_corner();
    const double x = lo.x + kGrid * std::round(rng.uniform(0.0, hi.x - lo.x) / kGrid);
    const double y = lo.y + kGrid * std::round(rng.uniform(0.0, hi.y - lo.y) / kGrid);
    return Vec2{x, y};
  };
  for (int tries = 0; tries < 5000 && static_cast<int>(out.size()) < kQueries; ++tries) {
    const Vec2 a = node(), b = node();
    if (!map.is_free(a, kRadius + 0.05) || !map.is_free(b, kRadius + 0.05)) continue;
    if (std::hypot(a.x - b.x, a.y - b.y) < 5.0 || map.segment_free(a, b, kRadius)) continue;
    const double opt = grid_optimum(map, a, b);
    if (!std::isfinite(opt)) continue;
    out.push_back({{a.x, a.y, rng.uniform(-3.0, 3.0)}, {b.x, b.y, rng.uniform(-3.0, 3.0)}, opt});
  }
  return out;
}

// Concatenation without `const char* + std::string` (GCC 12 -Wrestrict false positive).
std::string join(std::initializer_list<std::string> parts) {
  std::string out;
  for (const std::string& p : parts) out += p;
  return out;
}

const std::vector<Scene>& scenes() {
  static const std::vector<Scene> all = [] {
    std::vector<Scene> s;
    const std::vector<MapDescription> maps{corridor_map(1.2, 10.0), rooms_map(), open_hall_map(),
                                           warehouse_map(30.0, 1), warehouse_map(40.0, 2)};
    std::uint64_t seed = 11;
    for (const MapDescription& m : maps) {
      auto g = MapGeometry::build(m);
      auto geometry = std::make_shared<const MapGeometry>(std::move(g).value());
      std::string name = m.name;
      if (m.name == "warehouse")
        name = join({name, "-", std::to_string(static_cast<int>(m.max_corner.x))});
      s.push_back({name, geometry, make_queries(*geometry, seed++)});
    }
    return s;
  }();
  return all;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(
      std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

void BM_Plan(benchmark::State& state, const std::string& planner_name, size_t scene_index,
             double optimize_time_s, int attempts) {
  const Scene& scene = scenes()[scene_index];
  PlannerConfig c;
  c.planner = planner_name;
  c.footprint_radius = kRadius;
  c.optimize_time_s = optimize_time_s;
  c.attempts = attempts;
  auto planner = PathPlanner::create(scene.map, c);
  if (!planner) {
    state.SkipWithError(planner.error().message.c_str());
    return;
  }
  std::vector<double> times_ms, ratios, raw_ratios;
  int tries = 0, successes = 0;
  for (auto _ : state) {
    for (const Query& q : scene.queries) {
      const auto path = planner->plan(q.start, q.goal);
      ++tries;
      if (!path) continue;
      ++successes;
      times_ms.push_back(1e3 * path->planning_time_s);
      ratios.push_back(path->length_m / q.optimum);
      raw_ratios.push_back(path->raw_length_m / q.optimum);
    }
  }
  state.counters["queries"] = static_cast<double>(scene.queries.size());
  state.counters["median_ms"] = percentile(times_ms, 0.5);
  state.counters["p95_ms"] = percentile(times_ms, 0.95);
  state.counters["success"] = tries ? static_cast<double>(successes) / tries : 0.0;
  state.counters["length_ratio"] = percentile(ratios, 0.5);
  state.counters["length_ratio_p95"] = percentile(ratios, 0.95);
  state.counters["raw_ratio"] = percentile(raw_ratios, 0.5);
}

// Fleets on the open hall: robots on a 5 m-spaced lattice, each sent to another robot's start
// shifted by half a cell (so that their paths cross the hall and each other).
void BM_Deconflict(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  auto g = MapGeometry::build(open_hall_map());
  auto map = std::make_shared<const MapGeometry>(std::move(g).value());
  Rng rng(5);
  std::vector<Vec2> cells;
  for (double x = 1.5; x < 29.0; x += 2.5) {
    for (double y = 1.5; y < 29.0; y += 2.5) {
      if (map->is_free({x, y}, 0.6) && map->is_free({x + 1.25, y + 1.25}, 0.6))
        cells.push_back({x, y});
    }
  }
  std::vector<RobotTask> tasks;
  std::vector<int> order(cells.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (size_t i = order.size(); i > 1; --i)
    std::swap(order[i - 1],
              order[static_cast<size_t>(rng.uniform_int(0, static_cast<int>(i) - 1))]);
  for (int i = 0; i < robots && i < static_cast<int>(cells.size()); ++i) {
    const Vec2 s = cells[static_cast<size_t>(i)];
    const Vec2 t = cells[static_cast<size_t>(order[static_cast<size_t>(i)])];
    tasks.push_back(
        {join({"robot-", std::to_string(i)}), {s.x, s.y, 0.0}, {t.x + 1.25, t.y + 1.25, 0.0}});
  }
  double deconfliction = 0.0, planning = 0.0, waits = 0.0;
  int runs = 0;
  for (auto _ : state) {
    const auto plan = plan_fleet(map, tasks);
    if (!plan) {
      state.SkipWithError(plan.error().message.c_str());
      return;
    }
    deconfliction += plan->deconfliction_time_s;
    planning += plan->planning_time_s;
    waits = static_cast<double>(plan->waits.size());
    ++runs;
  }
  state.counters["robots"] = static_cast<double>(tasks.size());
  state.counters["deconfliction_ms"] = 1e3 * deconfliction / runs;
  state.counters["planning_ms"] = 1e3 * planning / runs;
  state.counters["waits"] = waits;
}

void BM_BuildGeometry(benchmark::State& state) {
  const MapDescription m = warehouse_map(30.0, 1);
  for (auto _ : state) benchmark::DoNotOptimize(MapGeometry::build(m));
}

const bool registered = [] {
  set_random_seed(1);
  const std::vector<std::string> names{"corridor", "rooms", "open-hall", "warehouse-30",
                                       "warehouse-40"};
  for (const std::string& planner : planner_names()) {
    for (size_t i = 0; i < names.size(); ++i) {
      benchmark::RegisterBenchmark(
          join({"plan/", planner, "/", names[i]}).c_str(),
          [planner, i](benchmark::State& s) { BM_Plan(s, planner, i, 0.0, 1); })
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const std::string planner : {"rrtstar", "bitstar"}) {
    benchmark::RegisterBenchmark(
        join({"plan-refine20ms/", planner, "/warehouse-30"}).c_str(),
        [planner](benchmark::State& s) { BM_Plan(s, planner, 3, 0.02, 1); })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string planner : {"rrtconnect", "kpiece1"}) {
    for (size_t i = 0; i < names.size(); ++i) {
      benchmark::RegisterBenchmark(
          join({"plan-4attempts/", planner, "/", names[i]}).c_str(),
          [planner, i](benchmark::State& s) { BM_Plan(s, planner, i, 0.0, 4); })
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("deconflict", BM_Deconflict)
      ->Arg(10)
      ->Arg(50)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("build_geometry/warehouse-30", BM_BuildGeometry)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
