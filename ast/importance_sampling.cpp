// Importance sampling (docs/ESTIMATE.md): a Gaussian-mixture proposal shared by every step,
// fitted by the cross-entropy method on a share of the budget (cross_entropy.cpp), then episodes
// under it with a defensive share of the nominal, weighted by p / q.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "ast/estimation.h"
#include "sim/rng.h"
#include "sim/stats.h"

namespace mldm::ast::estimation {

Estimate ImportanceSampling(Workers& workers, Runner& runner, const EstimateConfig& c,
                            const std::vector<ast::Disturbance>& nominal, const std::vector<std::string>& kinds) {
  Estimate e;
  e.method = "is";
  e.probability_of = ProbabilityOf(c, workers.systems());
  Mixture q{{1.0}, {std::nullopt}};
  const std::int64_t fit_budget = static_cast<std::int64_t>(c.ce_budget_share * static_cast<double>(c.budget.sim_steps));
  std::int64_t used = 0;
  std::int64_t next = 0;  // episode index, so that every episode has its own seed
  const std::uint64_t base = sim::SplitSeed(c.seed, "is");
  auto run = [&](const Mixture& m) {
    return [&, m](std::int64_t i) {
      return RunEpisode(workers, base ^ sim::Mix64(static_cast<std::uint64_t>(i)), &m, c.max_steps, nominal, runner.hooks());
    };
  };
  const EpisodeShape shape{kinds.size(), workers.systems(), nominal.size(), c.max_steps, true};
  bool reached = false;
  for (int it = 0; it < c.ce_iterations && !reached && used < fit_budget && !runner.stopped(); ++it) {
    const auto eps = RunToBudget(runner, "fit", run(q), shape, fit_budget - used, c.ce_population, next, used);
    if (runner.stopped()) break;
    next += static_cast<std::int64_t>(eps.size());
    used += Steps(eps);
    if (static_cast<int>(eps.size()) < 2) break;
    std::vector<const Episode*> sorted;
    for (const auto& ep : eps) sorted.push_back(&ep);
    std::stable_sort(sorted.begin(), sorted.end(), [](const Episode* a, const Episode* b) { return a->score > b->score; });
    const std::size_t n_elite = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(c.ce_elite * static_cast<double>(sorted.size()))));
    const double gamma = sorted[std::min(n_elite, sorted.size()) - 1]->score;
    std::vector<const Episode*> elite;
    for (const Episode* ep : sorted)
      if (ep->score >= std::min(gamma, 0.0)) elite.push_back(ep);
    if (gamma >= 0.0) reached = true;  // the elite are all failures: the last fit
    const std::vector<int> label = ClusterElite(elite, c.mixture);
    // Every process fits the same elite; rank 0's fit is the one all of them use.
    const Mixture fitted = runner.RankZeros(FitMixture(elite, label, c.mixture, nominal, c.min_stddev), EncodeMixture, DecodeMixture);
    if (fitted.weight.empty()) break;
    q = fitted;
    ++e.ce_fits;
  }
  e.fit_steps = used;
  if (!reached && !runner.stopped()) e.warnings.push_back("the cross-entropy fit did not reach the failure level within its share of the budget");
  // The final mixture keeps a share of the nominal (defensive importance sampling).
  Mixture final_q;
  for (std::size_t j = 0; j < q.weight.size(); ++j) {
    if (!q.component[j]) continue;
    final_q.weight.push_back((1.0 - c.defensive) * q.weight[j]);
    final_q.component.push_back(q.component[j]);
  }
  const double nominal_share = final_q.weight.empty() ? 1.0 : c.defensive;
  if (nominal_share > 0.0) {
    final_q.weight.push_back(nominal_share);
    final_q.component.push_back(std::nullopt);
  }
  const double sum_w = std::accumulate(final_q.weight.begin(), final_q.weight.end(), 0.0);
  for (double& w : final_q.weight) w /= sum_w;

  std::vector<Episode> eps;
  if (!runner.stopped())
    eps = RunToBudget(runner, "episodes", run(final_q), shape, c.budget.sim_steps - used, std::numeric_limits<std::int64_t>::max(), next, used);
  e.sim_steps = used + Steps(eps);
  e.episodes = static_cast<std::int64_t>(eps.size());
  const double n = static_cast<double>(e.episodes);
  if (e.episodes == 0) {
    if (!runner.stopped()) e.warnings.push_back("no budget left after the fit");
    e.weight_cv = kInf;
    return NoEstimate(e, kinds, runner);
  }
  std::vector<double> wf(eps.size(), 0.0);
  std::vector<std::vector<double>> wk(kinds.size(), std::vector<double>(eps.size(), 0.0));
  double sum = 0.0, sum2 = 0.0, wmax = 0.0;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    if (!eps[i].failed) continue;
    ++e.failures;
    const double w = std::exp(eps[i].log_w);
    wf[i] = w;
    wk[static_cast<std::size_t>(eps[i].kind)][i] = w;
    sum += w;
    sum2 += w * w;
    wmax = std::max(wmax, w);
  }
  e.p = sum / n;
  double var = 0.0;
  for (double w : wf) var += (w - e.p) * (w - e.p);
  var /= std::max(1.0, n - 1.0);
  e.std_error = std::sqrt(var / n);
  const double z = sim::NormalQuantile(0.5 + c.level / 2.0);
  e.ci_low = std::max(0.0, e.p - z * e.std_error);
  e.ci_high = std::min(1.0, e.p + z * e.std_error);  // a probability: the interval stays in [0, 1]
  BySystem(e, eps, workers.systems(), &wf);
  e.ess = sum2 > 0.0 ? sum * sum / sum2 : 0.0;
  e.max_weight_share = sum > 0.0 ? wmax / sum : 0.0;
  e.weight_cv = e.p > 0.0 ? std::sqrt(var) / e.p : kInf;
  // With no failure (overall, or of a kind) under q the normal interval would be [0, 0]. Then
  // P_q(failure) is below the exact binomial bound, and a weight is at most 1 / (the nominal's
  // share of the mixture), so p = E_q[w 1{failure}] is below their product.
  const double w_max = nominal_share > 0.0 ? 1.0 / nominal_share : kInf;
  const double none_seen = std::min(1.0, w_max * ClopperPearson(0, e.episodes, c.level).hi);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    double s = 0.0, v = 0.0;
    std::int64_t f = 0;
    for (double w : wk[k]) {
      s += w;
      f += w > 0.0;
    }
    const double pk = s / n;
    for (double w : wk[k]) v += (w - pk) * (w - pk);
    const double se = std::sqrt(v / std::max(1.0, n - 1.0) / n);
    e.by_kind[kinds[k]] = {pk, std::max(0.0, pk - z * se), f > 0 ? std::min(1.0, pk + z * se) : none_seen, f};
  }
  if (e.failures == 0) {
    e.ci_high = none_seen;
    e.warnings.push_back("no failure under the proposal: the interval's upper end is the binomial bound on failures under it times the largest weight");
  }
  else if (e.ess < 30.0 || e.max_weight_share > 0.3)
    e.warnings.push_back("degenerate weights: effective sample size " + std::to_string(e.ess) + ", the largest weight " +
                         std::to_string(e.max_weight_share) + " of the total; the interval is not to be trusted");
  Finish(e, runner);
  return e;
}

}  // namespace mldm::ast::estimation
