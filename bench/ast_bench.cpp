// Micro-benchmarks of the AST solvers on walk1d (docs/PERFORMANCE.md lists the figures and
// commands): MCTS iterations, the cost of expanding a node as the tree gets deeper, MCTS
// iterations at a given tree depth, and peak memory.
#include <benchmark/benchmark.h>
#include <algorithm>

#include <cmath>
#include <fstream>
#include <string>

#include "ast/mcts.h"
#include "ast/walk1d.h"
#include "search/robot_system.h"
#include "sim/scenario.h"

namespace {

using namespace mldm;

// The process's resident set: its peak since the last ResetPeakRss (VmHWM), in MB; 0 where
// /proc does not say.
double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}
double RssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}
// Linux: writing 5 to clear_refs resets the peak to the current resident set.
void ResetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }

// A walk that never fails, so that every episode runs to its horizon.
ast::Walk1d NoFailureWalk(int horizon) {
  ast::Walk1dParams p;
  p.threshold = 1e9;
  p.horizon = horizon;
  return ast::Walk1d(p);
}

// A whole MCTS search of 2000 iterations (default parameters) on walk1d with episodes of
// range(0) steps and a threshold at two standard deviations of the final position, so that
// about one episode in ten fails at every depth, as in the classic walk. range(1):
// ast.mcts.snapshot_every (the default is 16). Items are MCTS iterations.
void BM_MctsSearch(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  ast::Walk1dParams p;
  p.horizon = depth;
  p.threshold = 2.0 * std::sqrt(static_cast<double>(depth));
  ast::SolverConfig config;
  config.budget.iterations = 2000;
  config.mcts.max_depth = depth;
  config.mcts.snapshot_every = static_cast<int>(state.range(1));
  double sim_steps = 0.0, replay_steps = 0.0;
  for (auto _ : state) {
    ast::Walk1d walk(p);
    const ast::SolverResult r = ast::Mcts(walk, config).Run();
    sim_steps = static_cast<double>(r.stats.sim_steps);
    replay_steps = static_cast<double>(r.stats.replay_steps);
  }
  state.SetItemsProcessed(state.iterations() * config.budget.iterations);
  state.counters["steps_per_iteration"] = sim_steps / config.budget.iterations;
  state.counters["replay_steps_per_iteration"] = replay_steps / config.budget.iterations;
}
BENCHMARK(BM_MctsSearch)->ArgsProduct({{10, 50, 100}, {1, 16}})->Unit(benchmark::kMillisecond);

// k = 1, alpha = 0: one child a node, so that `n` iterations grow a chain n nodes deep. With
// `snapshot_every` = e > 0 the nodes at depths that are multiples of e keep their state (1:
// every node); with 0 (the memory cap at 0) a state is replayed from the root.
ast::SolverConfig ChainConfig(int max_depth, std::int64_t snapshot_every) {
  ast::SolverConfig config;
  config.mcts.k = 1.0;
  config.mcts.alpha = 0.0;
  config.mcts.max_depth = max_depth;
  config.mcts.max_snapshots = snapshot_every > 0 ? 1000000 : 0;
  config.mcts.snapshot_every = static_cast<int>(std::max<std::int64_t>(1, snapshot_every));
  return config;
}

// Expanding a node at depth range(0): load its state and take the step. With snapshots
// (range(1) = 1) that is one restore whatever the depth; without (the memory cap at 0) it
// replays the whole path from the root.
void BM_MctsExpandAtDepth(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  ast::Walk1d walk = NoFailureWalk(depth + 1);
  ast::Mcts mcts(walk, ChainConfig(depth + 1, state.range(1)));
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

// MCTS iterations at tree depth range(0): a chain of that depth (k = 1, alpha = 0: one child a
// node) over a walk that never fails, with episodes of depth + 10 steps. Every timed iteration
// descends the whole chain, loads the state of its deepest node (range(1) = 1: one restore of
// its snapshot; 0: the memory cap at 0, replaying the chain from the root), rolls out the last
// 10 steps and backs up. Items are MCTS iterations.
void BM_MctsIterationAtDepth(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  ast::Walk1d walk = NoFailureWalk(depth + 10);
  ast::Mcts mcts(walk, ChainConfig(depth, state.range(1)));
  for (int i = 0; i < depth; ++i) mcts.Iterate();  // the chain
  for (auto _ : state) mcts.Iterate();
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(1) ? "snapshots" : "replay from the root");
}
BENCHMARK(BM_MctsIterationAtDepth)->ArgsProduct({{10, 50, 100}, {1, 0}})->Unit(benchmark::kNanosecond);

// Peak memory of a whole default MCTS search of range(0) iterations: on the classic walk
// (range(1) = 0: threshold 10, horizon 30; most iterations end at nodes already known to be
// terminal, so the tree stays small) and on a walk of 100 steps that never fails (range(1) = 1:
// about one new node an iteration, up to the default cap of 100000 snapshots and beyond it).
// The figure is the process's peak resident set during the search less the resident set before.
void BM_MctsSearchMemory(benchmark::State& state) {
  const ast::Walk1dParams p = state.range(1) ? ast::Walk1dParams{0.0, 1e9, 100, 1.0} : ast::Walk1dParams{};
  ast::SolverConfig config;
  config.budget.iterations = static_cast<int>(state.range(0));
  double peak = 0.0, nodes = 0.0, snapshots = 0.0;
  for (auto _ : state) {
    const double before = RssMb();
    ResetPeakRss();
    ast::Walk1d walk(p);
    const ast::SolverResult r = ast::Mcts(walk, config).Run();
    peak = PeakRssMb() - before;
    nodes = static_cast<double>(r.stats.tree_nodes);
    snapshots = static_cast<double>(r.stats.stored_snapshots);
  }
  state.counters["peak_rss_mb"] = peak;
  state.counters["tree_nodes"] = nodes;
  state.counters["snapshots"] = snapshots;
  state.SetItemsProcessed(state.iterations() * config.budget.iterations);
  state.SetLabel(state.range(1) ? "horizon 100, no failure" : "threshold 10, horizon 30");
}
BENCHMARK(BM_MctsSearchMemory)->Args({100000, 0})->Args({10000, 1})->Args({50000, 1})->Unit(benchmark::kMillisecond)->Iterations(1);

// The same on the robot: MLDM on the cave (seed 1), one AST step a simulated second with the
// nominal disturbance model, episodes of depth + 5 steps, so that every timed iteration
// descends a chain of range(0) nodes, loads the deepest one's state (restoring its snapshot, or
// with the cap at 0 replaying the chain from the root), rolls out 5 steps and backs up. Building
// the chain takes about depth^2 / 2 steps, so these run a fixed number of iterations. range(1):
// ast.mcts.snapshot_every (0: no snapshots). Also reported: the growth of the resident set while
// the chain was built, per stored snapshot and per tree node.
void BM_RobotMctsIterationAtDepth(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  search::RobotSystemConfig rc;
  rc.stress.horizon_s = depth + 5.0;
  search::RobotSystem robot(sim::LoadScenario("cave"), rc);
  ast::Mcts mcts(robot, ChainConfig(depth, state.range(1)));
  const double before = RssMb();
  for (int i = 0; i < depth; ++i) mcts.Iterate();  // the chain
  const double growth = RssMb() - before;
  std::int64_t snapshots = 0;
  for (const auto& n : mcts.nodes()) snapshots += n.snapshot ? 1 : 0;
  for (auto _ : state) mcts.Iterate();
  state.SetItemsProcessed(state.iterations());
  if (state.range(1) && snapshots > 1) state.counters["kb_per_snapshot"] = growth * 1024.0 / static_cast<double>(snapshots - 1);
  double accounted = 0.0;
  for (std::size_t i = 1; i < mcts.nodes().size(); ++i)
    if (mcts.nodes()[i].snapshot) accounted += static_cast<double>(mcts.nodes()[i].snapshot->Bytes());
  if (state.range(1) && snapshots > 1) state.counters["accounted_kb_per_snapshot"] = accounted / 1024.0 / static_cast<double>(snapshots - 1);
  state.counters["kb_per_node"] = growth * 1024.0 / static_cast<double>(mcts.nodes().size() - 1);
  state.counters["chain_depth"] = mcts.nodes().back().depth;
  state.SetLabel(state.range(1) == 1 ? "snapshots" : state.range(1) ? "sparse snapshots" : "replay from the root");
}
BENCHMARK(BM_RobotMctsIterationAtDepth)->Args({10, 1})->Args({50, 1})->Args({100, 1})->Iterations(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RobotMctsIterationAtDepth)->Args({50, 16})->Args({100, 16})->Iterations(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RobotMctsIterationAtDepth)->Args({10, 0})->Args({50, 0})->Args({100, 0})->Iterations(5)->Unit(benchmark::kMillisecond);

// Save and Restore of the robot's state: MLDM on the cave (seed 1) after range(0) nominal AST
// steps of a second. Save copies the state (its grids share their tiles with the live one);
// Restore copies a snapshot back. Reported: the snapshot's own bytes (SimState::Bytes) just
// after a step, what the memory cap counts.
void BM_RobotSaveRestore(benchmark::State& state) {
  search::RobotSystemConfig rc;
  rc.stress.horizon_s = 1000.0;
  search::RobotSystem robot(sim::LoadScenario("cave"), rc);
  robot.Reset(1);
  for (int i = 0; i < state.range(0); ++i) robot.Step(0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(i + 1));
  const auto before = robot.Save();  // kept: the tiles it shares are not counted as the next snapshot's own
  robot.Step(12345);
  const auto after = robot.Save();  // holds what the step wrote
  const bool save = state.range(1) != 0;
  for (auto _ : state) {
    if (save) {
      benchmark::DoNotOptimize(robot.Save());
    } else {
      robot.Restore(*after);
    }
  }
  state.counters["own_kb"] = static_cast<double>(after->Bytes()) / 1024.0;
  state.SetLabel(save ? "Save" : "Restore");
  (void)before;
}
BENCHMARK(BM_RobotSaveRestore)->Args({10, 1})->Args({10, 0})->Args({100, 1})->Args({100, 0})->Unit(benchmark::kMicrosecond);

}  // namespace
