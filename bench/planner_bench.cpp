// Micro-benchmarks of the planner components (docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>

#include "planner/astar.h"
#include "planner/kinodynamic.h"
#include "planner/planner.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace {

using namespace mldm;

const char* kAlgorithms[] = {"lbfgs", "slsqp", "ccsaq", "gauss_newton"};

// One solve along an S-shaped reference from a moving start, as a planning cycle does.
void BM_Kinodynamic(benchmark::State& state) {
  planner::KinoParams p;
  p.algorithm = kAlgorithms[state.range(0)];
  const sim::RobotParams robot;
  const std::vector<sim::Vec2> path{{0, 0}, {3, 0}, {3, 3}, {0, 6}};
  int i = 0, evaluations = 0;
  double cost = 0;
  for (auto _ : state) {
    const auto r = planner::PlanKinodynamic(p, robot, {0, 0, 0.01 * (i++ % 100)}, 0.5, 0.0, path);
    evaluations += r.evaluations;
    cost += r.cost;
    benchmark::DoNotOptimize(r.discrepancy_m);
  }
  state.SetLabel(p.algorithm);
  state.counters["evaluations"] = benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
  state.counters["cost"] = benchmark::Counter(cost, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Kinodynamic)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// A* across a 30 m x 30 m window of a map with a wall and a gap.
void BM_Astar(benchmark::State& state) {
  planner::RobotMap map({0, 0}, {30, 30}, planner::MapParams{});
  const auto& g = map.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x)
      map.Set(x, y, (x == g.nx / 2 && y < g.ny - 10) ? planner::CellState::kOccupied : planner::CellState::kFree);
  const sim::TerrainBelief terrain(sim::GridSpec::Covering({0, 0}, {30, 30}, 0.5));
  const planner::CostGrid costs(map, terrain, sim::TerrainSensorParams{}, planner::CostParams{}, {0, 0}, {30, 30});
  for (auto _ : state) {
    const auto r = planner::Astar(costs, {2.25, 2.25}, {27.75, 2.25});
    benchmark::DoNotOptimize(r->cost);
  }
}
BENCHMARK(BM_Astar)->Unit(benchmark::kMicrosecond);

void BM_CostGrid(benchmark::State& state) {
  planner::RobotMap map({0, 0}, {30, 30}, planner::MapParams{});
  const sim::TerrainBelief terrain(sim::GridSpec::Covering({0, 0}, {30, 30}, 0.5));
  for (auto _ : state) {
    const planner::CostGrid costs(map, terrain, sim::TerrainSensorParams{}, planner::CostParams{}, {0, 0}, {30, 30});
    benchmark::DoNotOptimize(costs.grid().nx);
  }
}
BENCHMARK(BM_CostGrid)->Unit(benchmark::kMicrosecond);

// The parts of one planning cycle, on the state an MLDM run in the maze reaches after five
// minutes (the map, the terrain belief and the global IRM of that moment).
namespace cycle_parts {

struct Moment {
  sim::World world{sim::LoadScenario("maze"), sim::SimParams{}};
  planner::PlannerConfig config;
  std::unique_ptr<planner::Planner> stack;
  sim::EpisodeState state;
  sim::Vec2 robot;
  planner::RobotMap map_before;  // the map one planning cycle (1 s) earlier
  Moment() {
    stack = std::make_unique<planner::Planner>(config, world, 1);
    state = sim::Reset(world, 1);
    bool scanned = true;
    while (state.time_s(world) < 300.0) {
      scanned = sim::Step(world, state, stack->Command(world, state, scanned)).scanned;
      if (state.time_s(world) < 299.0) map_before = stack->map();
    }
    robot = state.estimated_pose.position();
  }
  planner::CostGrid Costs() const {
    const double half = config.exec.window_m / 2;
    return planner::CostGrid(stack->map(), state.terrain_belief, world.params().terrain_sensor, config.cost,
                             robot - sim::Vec2{half, half}, robot + sim::Vec2{half, half},
                             planner::ClearanceReadUpTo(config, stack->map().grid().resolution_m));
  }
};

const Moment& At() {
  static const Moment m;
  return m;
}

void BM_Cycle_CostGrid(benchmark::State& st) {
  const Moment& m = At();
  for (auto _ : st) benchmark::DoNotOptimize(m.Costs().grid().nx);
}
BENCHMARK(BM_Cycle_CostGrid)->Unit(benchmark::kMicrosecond);

void BM_Cycle_Frontiers(benchmark::State& st) {
  // A full extraction over the whole map (ExtractFrontiers).
  const Moment& m = At();
  std::size_t n = 0;
  for (auto _ : st) n += planner::ExtractFrontiers(m.stack->map(), m.config.frontier).size();
  st.counters["frontiers"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Cycle_Frontiers)->Unit(benchmark::kMicrosecond);

void BM_Cycle_FrontiersCached(benchmark::State& st) {
  // As the planner extracts them, with FrontierCache: each extraction alternates between the
  // map one cycle earlier and the current one, so it redoes what one cycle of scans changed.
  const Moment& m = At();
  planner::FrontierCache cache;
  cache.Extract(m.map_before, m.config.frontier);
  std::size_t n = 0;
  bool now = true;
  for (auto _ : st) {
    n += cache.Extract(now ? m.stack->map() : m.map_before, m.config.frontier).size();
    now = !now;
  }
  st.counters["frontiers"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Cycle_FrontiersCached)->Unit(benchmark::kMicrosecond);

void BM_Cycle_Dijkstra(benchmark::State& st) {
  const Moment& m = At();
  const planner::CostGrid costs = m.Costs();
  for (auto _ : st) benchmark::DoNotOptimize(planner::Dijkstra(costs, m.robot).cost.size());
}
BENCHMARK(BM_Cycle_Dijkstra)->Unit(benchmark::kMicrosecond);

void BM_Cycle_GlobalIrmUpdate(benchmark::State& st) {
  const Moment& m = At();
  const planner::CostGrid costs = m.Costs();
  const auto distances = planner::Dijkstra(costs, m.robot);
  const auto frontiers = planner::ExtractFrontiers(m.stack->map(), m.config.frontier);
  for (auto _ : st) {
    planner::GlobalIrm irm = m.stack->global_irm();
    irm.Apply(irm.ComputeUpdates(m.stack->map(), m.state.terrain_belief, m.world.params().terrain_sensor, m.robot, frontiers,
                                 m.config.global_irm, &costs, &distances));
    benchmark::DoNotOptimize(irm.nodes().size());
  }
}
BENCHMARK(BM_Cycle_GlobalIrmUpdate)->Unit(benchmark::kMicrosecond);

void BM_Cycle_GlobalPaths(benchmark::State& st) {
  const Moment& m = At();
  const planner::CostGrid costs = m.Costs();
  const auto distances = planner::Dijkstra(costs, m.robot);
  for (auto _ : st)
    benchmark::DoNotOptimize(m.stack->global_irm()
                                 .ShortestPaths(m.stack->map(), m.robot, m.config.global.risk_weight, m.config.global_irm, costs,
                                                distances)
                                 .cost.size());
}
BENCHMARK(BM_Cycle_GlobalPaths)->Unit(benchmark::kMicrosecond);

void BM_Cycle_LocalPolicy(benchmark::State& st) {
  const Moment& m = At();
  const planner::CostGrid costs = m.Costs();
  for (auto _ : st) {
    const planner::LocalIrm irm(m.stack->map(), costs, m.robot, m.config.local_irm);
    benchmark::DoNotOptimize(planner::SolveLocalPolicy(irm, m.robot, m.config.local).utility);
  }
}
BENCHMARK(BM_Cycle_LocalPolicy)->Unit(benchmark::kMicrosecond);

void BM_Cycle_AstarAndKino(benchmark::State& st) {
  // x_A* to the decision's goal and x_kino along it: done once per policy per cycle.
  const Moment& m = At();
  const planner::CostGrid costs = m.Costs();
  const planner::Decision& d = m.stack->last_decision();
  const sim::Vec2 goal = (d.chosen == planner::PolicyKind::kGlobal ? d.global : d.local).astar_path.back();
  for (auto _ : st) {
    const auto a = planner::Astar(costs, m.robot, goal);
    if (!a) st.SkipWithError("no path");
    const auto k = planner::PlanKinodynamic(m.config.kino, m.world.params().robot, m.state.estimated_pose, 0.5, 0.0, a->path,
                                            &costs);
    benchmark::DoNotOptimize(k.discrepancy_m);
  }
}
BENCHMARK(BM_Cycle_AstarAndKino)->Unit(benchmark::kMicrosecond);

void BM_Scan_MapIntegrate(benchmark::State& st) {
  // Between cycles, every scan (5 Hz): the map update.
  const Moment& m = At();
  planner::RobotMap map = m.stack->map();
  for (auto _ : st) {
    map.Integrate(m.state.estimated_pose, m.state.scan, m.world.params().lidar.range_m);
    benchmark::DoNotOptimize(map.seen_cells());
  }
}
BENCHMARK(BM_Scan_MapIntegrate)->Unit(benchmark::kMicrosecond);

}  // namespace cycle_parts

}  // namespace
