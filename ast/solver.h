/// @file
/// The AST solvers behind one interface: their parameters with defaults, budgets, statistics,
/// and the factory and key=value parameter registry that the command line calls.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/reward.h"
#include "ast/simulation.h"
#include "ast/trace.h"
#include "sim/config.h"

namespace mldm::ast {

/// The longest episode, by default, for the solvers and the estimators alike: an episode still
/// running after this many steps ends as a miss (SolverConfig::max_steps, EstimateConfig::max_steps).
inline constexpr int kDefaultMaxSteps = 100000;

/// What ends a search: the first of its limits reached. A limit of 0 is no limit; with all
/// three 0 (the default) the search runs kDefaultIterations iterations. So a budget of steps
/// alone, or of seconds alone, is exactly that. Limits are checked between iterations, so the
/// last iteration finishes. Every iteration costs at least one unit of a step budget, so that no
/// configuration runs for ever. Iteration and step budgets give bit-for-bit repeatable
/// searches; a wall-clock budget does not (how much gets done depends on the machine), though
/// each iteration it does is repeatable.
struct Budget {
  static constexpr int kDefaultIterations = 1000;  ///< the iterations of a budget with every limit 0
  int iterations = 0;  ///< an iteration is one episode (a rollout, for MCTS) for every solver
  /// Simulation::Step calls that advance the search (not replays), plus one unit for each
  /// iteration that makes none (MCTS passing through a terminal node, Stats::terminal_revisits).
  int sim_steps = 0;
  double seconds = 0.0;  ///< wall-clock seconds (not repeatable)
  /// Every limit is 0: kDefaultIterations iterations.
  bool Unset() const { return iterations == 0 && sim_steps == 0 && seconds == 0.0; }
  /// The iteration limit in force: `iterations`, or kDefaultIterations when no limit is set.
  int IterationLimit() const { return Unset() ? kDefaultIterations : iterations; }
};

/// MCTS with progressive widening over seed actions (docs/AST.md).
struct MctsParams {
  /// Progressive widening: a node passed through N times has ceil(k N^alpha) children
  /// (exactly so for k <= 1; a larger k adds at most one child a visit).
  ///@{
  double k = 1.0;
  double alpha = 0.5;
  ///@}
  /// UCB1 exploration constant. With `normalize` "none", in the units of the AST reward (nats);
  /// otherwise dimensionless, Q being rescaled to [0, 1] before the bonus is added. 0.3 with
  /// "siblings" was measured best (bench/search_quality.cpp, docs/AST.md "Which solver when").
  double c = 0.3;
  /// How Q is rescaled in UCB1: "none" (raw returns), "tree" (by the lowest and highest return
  /// backed up anywhere in the tree so far), "siblings" (by the lowest and highest Q among the
  /// children being compared).
  std::string normalize = "siblings";
  int max_depth = 100;  ///< tree depth; rollouts go on below it to the end of the episode
  /// The memory cap: once this many nodes (besides the root) hold a snapshot, new nodes keep
  /// none, and loading one restores the nearest ancestor's snapshot and replays the actions
  /// from there (the same results, more steps). Memory is about this times a snapshot's size.
  int max_snapshots = 100000;
  /// The memory cap in bytes: once the snapshots a tree holds add up to this many megabytes
  /// (SimState::Bytes), new nodes keep none, as above. It is for all the trees a process runs at
  /// once: a campaign gives each of its threads' trees an equal share (snapshot_share). The
  /// results never depend on it: a node without a snapshot is replayed exactly.
  double max_snapshot_mb = 4096.0;
  double snapshot_share = 1.0;  ///< of max_snapshot_mb this tree may use (set by the caller, not a parameter)
  /// Sparse snapshots: only nodes whose depth is a multiple of this keep one; loading any other
  /// node restores its nearest stored ancestor (at most snapshot_every - 1 levels up) and replays
  /// the actions from there. The results never depend on it; memory falls by about this factor
  /// and the replayed steps grow by at most snapshot_every - 1 an expansion (docs/AST.md).
  int snapshot_every = 16;
};

/// The cross-entropy method over Gaussian proposals (docs/AST.md).
struct CemParams {
  int population = 100;         ///< episodes per generation
  double elite_fraction = 0.1;  ///< the best share of a generation that the proposal is fitted to
  double smoothing = 0.7;       ///< new = smoothing * fit + (1 - smoothing) * old
  double min_stddev = 0.01;     ///< floor of a proposal stddev, as a fraction of the nominal one
  bool per_step = false;        ///< one proposal per step rather than one for every step
};

struct Stats;

/// Everything a solver runs with: its seeds, budget, the reward and each solver's parameters
/// (their keys and defaults: docs/AST.md, RegisterSolverConfig).
struct SolverConfig {
  std::uint64_t seed = 1;        ///< the solver's own random stream (actions, rollouts)
  std::uint64_t reset_seed = 1;  ///< passed to Simulation::Reset
  Budget budget;  ///< when the search stops
  int top_k = 10;          ///< failures kept, by total log-likelihood
  int max_steps = kDefaultMaxSteps;  ///< an episode still running after this many steps ends as a miss
  RewardParams reward;  ///< the AST reward (ast/reward.h)
  MctsParams mcts;      ///< MCTS's parameters
  CemParams cem;        ///< the cross-entropy method's parameters
  /// Optional, not a parameter: called between iterations (before each, and once the budget is
  /// spent) with the statistics so far; returning false ends the search there, as a spent
  /// budget would. For progress reports and for stopping on Ctrl-C; it must not touch the
  /// simulation. A search it stops early is not repeatable (where it stops depends on timing).
  std::function<bool(const Stats&)> monitor;

  /// Throws sim::InputError (file "ast") naming the first invalid field: what the registry's
  /// ranges cannot say, and every range too for configurations built in code.
  void Validate() const;
};

/// Binds every solver parameter (not the seeds) to `prefix + name`, e.g. "ast.mcts.k", for
/// configuration files and --set key=value; see docs/AST.md.
void RegisterSolverConfig(sim::ConfigRegistry& registry, SolverConfig& config, const std::string& prefix = "ast.");

/// A point of a search's progress: the best failure so far, and when it was found.
struct BestPoint {
  std::int64_t sim_steps = 0;  ///< Stats::sim_steps when the best failure improved
  double log_likelihood = 0.0;  ///< the best failure's log-likelihood from then on
  bool operator==(const BestPoint&) const = default;  ///< field by field
};

/// What a search did: its work, its failures and, for MCTS, its tree.
struct Stats {
  std::int64_t iterations = 0;    ///< iterations run: episodes (for MCTS, descents, terminal revisits included)
  std::int64_t sim_steps = 0;     ///< steps that advanced the search
  std::int64_t replay_steps = 0;  ///< steps that only rebuilt a state (MCTS beyond its snapshot cap)
  /// Iterations that stepped nothing (MCTS: a pass that ends at a terminal node); each costs one
  /// unit of a step budget.
  std::int64_t terminal_revisits = 0;
  std::map<std::string, std::int64_t> failures_by_kind;  ///< episodes that ended in each event kind
  std::vector<BestPoint> best_over_time;  ///< the best failure log-likelihood, each time it improved
  std::int64_t tree_nodes = 0;        ///< MCTS: nodes in the tree (0 for the other solvers)
  std::int64_t stored_snapshots = 0;  ///< MCTS: nodes holding a snapshot, the root included
  std::int64_t stored_snapshot_bytes = 0;  ///< MCTS: their SimState::Bytes, added up
  double wall_seconds = 0.0;          ///< the only figure that is not repeatable
};

/// What a search returns.
struct SolverResult {
  std::vector<Trace> failures;  ///< the top_k most likely distinct failures, best first
  Stats stats;                  ///< what it did
};

/// A solver, as MakeSolver makes it from a SolverConfig.
class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string Name() const = 0;  ///< "mcts", "random" or "cem"
  /// Resets `sim` with the configuration's reset_seed and searches it until the budget is spent.
  virtual SolverResult Solve(Simulation& sim) = 0;
};

/// "mcts", "random" or "cem"; an unknown name or an invalid configuration is a sim::InputError.
std::unique_ptr<Solver> MakeSolver(const std::string& name, const SolverConfig& config);
const std::vector<std::string>& SolverNames();  ///< the names MakeSolver takes, in that order

/// {"failures": [trace, ...], "stats": {...}} with the fields of Stats.
nlohmann::json ToJson(const SolverResult& result);

}  // namespace mldm::ast
