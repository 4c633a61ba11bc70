// The bookkeeping every solver shares: the budget, step counts, failure counts, the top-k
// failures and the best log-likelihood over time. A new solver builds on it the same way.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "ast/simulation.h"
#include "ast/solver.h"
#include "ast/trace.h"

namespace mldm::ast {

class Progress {
 public:
  Progress(const SolverConfig& config, const Simulation& sim);

  bool BudgetLeft() const;
  void EndIteration() { ++stats_.iterations; }
  // An iteration that ends at a terminal node without a step (Stats::terminal_revisits).
  void CountTerminalRevisit() { ++stats_.terminal_revisits; }

  // One step that advances the search (counted in sim_steps), nominal or under `proposal`.
  StepResult Step(Simulation& sim, std::uint64_t action_seed, const Proposal* proposal = nullptr);
  // One step that only rebuilds a state already reached before (counted in replay_steps).
  StepResult Replay(Simulation& sim, std::uint64_t action_seed);

  // Whether the episode ends with a step that brought it to `steps` steps.
  bool EndsEpisode(const StepResult& step, std::size_t steps) const {
    return step.event || step.done || steps >= static_cast<std::size_t>(config_.max_steps);
  }

  // An episode that ended with an event of `event_kind` and total nominal log-likelihood
  // `log_likelihood` (TotalLogLikelihood of its steps): counts it, and if it ranks among the
  // top k, keeps the trace that `make_trace` builds (actions, proposals and log_likelihoods;
  // the rest is filled in here).
  void RecordFailure(int event_kind, double log_likelihood, double distance, const std::function<Trace()>& make_trace);

  const SolverConfig& config() const { return config_; }
  Stats& stats() { return stats_; }
  // The result so far, with the wall time up to now.
  SolverResult Result() const;

 private:
  const SolverConfig& config_;
  std::vector<std::string> event_kinds_;
  std::chrono::steady_clock::time_point start_;
  Stats stats_;
  TopTraces top_;
};

}  // namespace mldm::ast
