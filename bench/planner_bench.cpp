// Micro-benchmarks of the planner components (docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>

#include "planner/astar.h"
#include "planner/kinodynamic.h"

namespace {

using namespace mldm;

const char* kAlgorithms[] = {"lbfgs", "slsqp", "ccsaq"};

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
BENCHMARK(BM_Kinodynamic)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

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

}  // namespace
