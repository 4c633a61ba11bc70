/// @file
/// Monte Carlo tree search with progressive widening over seed actions (Lee et al. 2020), the
/// AST solver proper. Nodes keep the simulation's snapshot after their action, so an
/// iteration restores and steps once instead of replaying from the root.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "ast/progress.h"
#include "ast/simulation.h"
#include "ast/solver.h"
#include "sim/rng.h"

namespace mldm::ast {

/// UCB1: q + c sqrt(ln(parent_visits) / visits).
double UcbScore(double q, std::int64_t visits, std::int64_t parent_visits, double c);
/// Q rescaled to [0, 1] by the range [lo, hi] it is compared within (0.5 when the range is empty
/// or not finite), so that UCB1's c is dimensionless (MctsParams::normalize). Never NaN: an
/// infinite Q is 0 or 1, a NaN 0, and the ranges are of the finite values only.
double NormalizedQ(double q, double lo, double hi);

/// The search tree and its iterations; RunMcts (and MakeSolver("mcts", ...)) runs one to its
/// budget. Exposed for tests and tools that look into the tree.
class Mcts {
 public:
  static constexpr std::size_t kNoNode = std::numeric_limits<std::size_t>::max();  ///< no node: the root's parent

  /// A node is the state after its action sequence from the root (transitions are
  /// deterministic given the seed, so a child per action suffices). Plain values in a flat
  /// vector, linked by indices.
  struct Node {
    std::size_t parent = kNoNode;  ///< the node's parent (kNoNode for the root)
    std::uint64_t action = 0;  ///< the seed that led here from the parent
    int depth = 0;             ///< steps from the root
    std::vector<std::size_t> children;  ///< in the order they were added
    std::int64_t visits = 0;   ///< N(s, a): iterations whose path went through this node
    double q = 0.0;            ///< Q(s, a): mean AST return from the step into this node on
    StepResult step;           ///< what that step did (the root's: only its distance)
    bool terminal = false;     ///< the episode ends here (event, done or the step cap)
    std::shared_ptr<const SimState> snapshot;  ///< the state here, unless beyond the cap
  };

  /// Resets `sim` (config.reset_seed) and makes the root; `sim` must outlive this.
  Mcts(Simulation& sim, const SolverConfig& config);

  /// One iteration: descend by UCB, widen or roll out, back up the return.
  void Iterate();
  /// Iterates until the budget is spent.
  SolverResult Run();

  const std::vector<Node>& nodes() const { return nodes_; }  ///< every node, the root first
  /// Puts the simulation into the state of `node`: restores its snapshot, or the nearest
  /// ancestor's and replays the actions below it. The cost of an expansion, less its step.
  void LoadState(std::size_t node);

 private:
  /// How many times the search has gone through `node` to a child: N(s) = sum of N(s, a).
  std::int64_t Descents(std::size_t node) const { return nodes_[node].visits - (node == 0 ? 0 : 1); }
  std::size_t Expand(std::size_t node);
  std::size_t SelectChild(std::size_t node) const;
  /// Random seed actions from the simulation's current state (that of `node`, the end of
  /// path_) to the end of the episode; returns the AST return of those steps.
  double Rollout(std::size_t node);
  /// The episode of path_ and the rollout buffers ended in an event.
  void RecordFailure(int event_kind, double distance);

  Simulation& sim_;
  SolverConfig config_;
  Progress progress_;
  sim::Rng rng_;
  std::vector<Node> nodes_;
  /// The lowest and highest return backed up into any node so far (normalize "tree").
  double return_lo_ = INFINITY, return_hi_ = -INFINITY;
  enum class Normalize { kNone, kTree, kSiblings } normalize_ = Normalize::kNone;
  std::int64_t stored_snapshots_ = 0;
  std::int64_t stored_bytes_ = 0;  ///< their SimState::Bytes
  bool MayStore() const;
  std::vector<std::size_t> path_;         ///< the current iteration's nodes, root first
  std::vector<std::size_t> replay_path_;  ///< LoadState's nodes without a snapshot
  std::vector<std::uint64_t> rollout_actions_;
  std::vector<double> rollout_log_likelihoods_;
};

/// Runs MCTS on `sim` with `config` until its budget is spent (config.Validate() first).
SolverResult RunMcts(Simulation& sim, const SolverConfig& config);

}  // namespace mldm::ast
