/// @file
/// The bookkeeping every solver shares: the budget, step counts, failure counts, the top-k
/// failures and the best log-likelihood over time. A new solver builds on it the same way.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "ast/simulation.h"
#include "ast/solver.h"
#include "ast/trace.h"

namespace mldm::ast {

/// A solver's running account of its search: budgets, statistics and the top-k failures.
class Progress {
 public:
  /// Starts the clock; `config` and `sim` (whose event kinds it names failures by) must outlive
  /// it.
  Progress(const SolverConfig& config, const Simulation& sim);

  /// Whether another iteration may start: no budget limit reached, and the monitor (if any)
  /// has not asked to stop.
  bool BudgetLeft() const;
  /// Counts one iteration (an episode, or an MCTS descent with its rollout) done.
  void EndIteration() { ++stats_.iterations; }
  /// An iteration that ends at a terminal node without a step (Stats::terminal_revisits).
  void CountTerminalRevisit() { ++stats_.terminal_revisits; }

  /// One step that advances the search (counted in sim_steps), nominal or under `proposal`.
  StepResult Step(Simulation& sim, std::uint64_t action_seed, const Proposal* proposal = nullptr);
  /// One step that only rebuilds a state already reached before (counted in replay_steps).
  StepResult Replay(Simulation& sim, std::uint64_t action_seed);

  /// Whether the episode ends with a step that brought it to `steps` steps.
  bool EndsEpisode(const StepResult& step, std::size_t steps) const {
    return step.event || step.done || steps >= static_cast<std::size_t>(config_.max_steps);
  }

  /// An episode that ended with an event of `event_kind` and total nominal log-likelihood
  /// `log_likelihood` (TotalLogLikelihood of its steps): counts it, and if it ranks among the
  /// top k, keeps the trace that `make_trace` builds (actions, proposals and log_likelihoods;
  /// the rest is filled in here).
  void RecordFailure(int event_kind, double log_likelihood, double distance, const std::function<Trace()>& make_trace);

  const SolverConfig& config() const { return config_; }  ///< the configuration searched with
  Stats& stats() { return stats_; }                       ///< the statistics so far
  /// The result so far, with the wall time up to now.
  SolverResult Result() const;

 private:
  const SolverConfig& config_;
  std::vector<std::string> event_kinds_;
  std::chrono::steady_clock::time_point start_;
  Stats stats_;
  TopTraces top_;
};

}  // namespace mldm::ast
