#include "ast/random_search.h"

#include "ast/progress.h"
#include "sim/rng.h"

namespace mldm::ast {

SolverResult RunRandomSearch(Simulation& sim, const SolverConfig& config) {
  config.Validate();
  Progress progress(config, sim);
  sim::Rng rng(config.seed, "ast.random");
  sim.Reset(config.reset_seed);
  const std::shared_ptr<const SimState> start = sim.Save();
  std::vector<std::uint64_t> actions;
  std::vector<double> log_likelihoods;
  while (progress.BudgetLeft()) {
    sim.Restore(*start);
    actions.clear();
    log_likelihoods.clear();
    while (true) {
      actions.push_back(rng.NextU64());
      const StepResult r = progress.Step(sim, actions.back());
      log_likelihoods.push_back(r.log_likelihood);
      if (!progress.EndsEpisode(r, actions.size())) continue;
      if (r.event) {
        progress.RecordFailure(r.event_kind, TotalLogLikelihood(log_likelihoods), r.distance, [&] {
          Trace t;
          t.actions = actions;
          t.log_likelihoods = log_likelihoods;
          return t;
        });
      }
      break;
    }
    progress.EndIteration();
  }
  return progress.Result();
}

}  // namespace mldm::ast
