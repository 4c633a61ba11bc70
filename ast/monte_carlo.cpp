// Plain Monte Carlo (docs/ESTIMATE.md): nominal episodes to the budget, the failure share
// with an exact binomial (Clopper-Pearson) interval, overall and by kind.
#include <cmath>
#include <limits>

#include "ast/estimation.h"
#include "sim/rng.h"

namespace mldm::ast::estimation {

Estimate MonteCarlo(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<ast::Disturbance>& nominal,
                    const std::vector<std::string>& kinds) {
  const std::uint64_t base = sim::SplitSeed(c.seed, "mc");
  const auto eps = RunToBudget(
      runner, "episodes",
      [&](std::int64_t i) {
        return RunEpisode(workers, base ^ sim::Mix64(static_cast<std::uint64_t>(i)), nullptr, c.max_steps, nominal, runner.hooks());
      },
      EpisodeShape{kinds.size(), workers.systems(), nominal.size(), c.max_steps, false}, c.budget.sim_steps, std::numeric_limits<std::int64_t>::max());
  Estimate e;
  e.method = "mc";
  e.probability_of = ProbabilityOf(c, workers.systems());
  e.episodes = static_cast<std::int64_t>(eps.size());
  e.sim_steps = Steps(eps);
  if (e.episodes == 0) return NoEstimate(e, kinds, runner);
  std::vector<std::int64_t> by_kind(kinds.size(), 0);
  for (const auto& ep : eps)
    if (ep.failed) {
      ++e.failures;
      ++by_kind[static_cast<std::size_t>(ep.kind)];
    }
  const double n = static_cast<double>(e.episodes);
  e.p = static_cast<double>(e.failures) / n;
  e.std_error = std::sqrt(e.p * (1.0 - e.p) / n);
  const BinomialInterval ci = ClopperPearson(e.failures, e.episodes, c.level);
  e.ci_low = ci.lo;
  e.ci_high = ci.hi;
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const BinomialInterval ck = ClopperPearson(by_kind[k], e.episodes, c.level);
    e.by_kind[kinds[k]] = {static_cast<double>(by_kind[k]) / n, ck.lo, ck.hi, by_kind[k]};
  }
  BySystem(e, eps, workers.systems());
  if (e.failures == 0)
    e.warnings.push_back("no failure seen in " + std::to_string(e.episodes) +
                         " episodes: the interval's upper end is the exact two-sided bound 1 - ((1 - level) / 2)^(1 / episodes)");
  Finish(e, runner);
  return e;
}

}  // namespace mldm::ast::estimation
