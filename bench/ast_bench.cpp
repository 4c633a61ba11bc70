// Micro-benchmarks of the AST solvers on walk1d (docs/PERFORMANCE.md lists the figures and
// commands): MCTS iterations, and the cost of expanding a node as the tree gets deeper.
#include <benchmark/benchmark.h>

#include <cmath>

#include "ast/mcts.h"
#include "ast/walk1d.h"

namespace {

using namespace mldm;

// A walk that never fails, so that every episode runs to its horizon.
ast::Walk1d NoFailureWalk(int horizon) {
  ast::Walk1dParams p;
  p.threshold = 1e9;
  p.horizon = horizon;
  return ast::Walk1d(p);
}

// A whole MCTS search of 2000 iterations (default parameters) on walk1d with episodes of
// range(0) steps and a threshold at two standard deviations of the final position, so that
// about one episode in ten fails at every depth, as in the classic walk. Items are MCTS
// iterations.
void BM_MctsSearch(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  ast::Walk1dParams p;
  p.horizon = depth;
  p.threshold = 2.0 * std::sqrt(static_cast<double>(depth));
  ast::SolverConfig config;
  config.budget.iterations = 2000;
  config.mcts.max_depth = depth;
  double sim_steps = 0.0;
  for (auto _ : state) {
    ast::Walk1d walk(p);
    sim_steps = static_cast<double>(ast::Mcts(walk, config).Run().stats.sim_steps);
  }
  state.SetItemsProcessed(state.iterations() * config.budget.iterations);
  state.counters["steps_per_iteration"] = sim_steps / config.budget.iterations;
}
BENCHMARK(BM_MctsSearch)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// Expanding a node at depth range(0): load its state and take the step. With snapshots
// (range(1) = 1) that is one restore whatever the depth; without (the memory cap at 0) it
// replays the whole path from the root.
void BM_MctsExpandAtDepth(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  ast::Walk1d walk = NoFailureWalk(depth + 1);
  ast::SolverConfig config;
  // k = 1, alpha = 0: one child a node, so `depth` iterations grow a chain to that depth.
  config.mcts.k = 1.0;
  config.mcts.alpha = 0.0;
  config.mcts.max_depth = depth + 1;
  config.mcts.max_snapshots = state.range(1) ? 1000000 : 0;
  ast::Mcts mcts(walk, config);
  for (int i = 0; i < depth; ++i) mcts.Iterate();
  std::size_t node = 0;
  while (mcts.nodes()[node].depth < depth) node = mcts.nodes()[node].children.front();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    mcts.LoadState(node);
    benchmark::DoNotOptimize(walk.Step(++seed));
  }
  state.SetLabel(state.range(1) ? "snapshots" : "replay from the root");
}
BENCHMARK(BM_MctsExpandAtDepth)->ArgsProduct({{10, 50, 100}, {1, 0}})->Unit(benchmark::kNanosecond);

}  // namespace
