#include "ast/cem.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ast/progress.h"
#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::ast {

namespace {

// One episode of a generation, as the fit and the ranking need it.
struct Episode {
  std::vector<std::uint64_t> actions;
  std::vector<double> log_likelihoods;
  std::vector<double> values;  // steps x dimensions, row per step
  bool event = false;
  double distance = 0.0;
  double log_likelihood = 0.0;
};

// Elite order: failures first, the more likely first; then misses, the nearer first.
bool Better(const Episode& a, const Episode& b) {
  if (a.event != b.event) return a.event;
  if (!a.event && a.distance != b.distance) return a.distance < b.distance;
  return a.log_likelihood > b.log_likelihood;
}

class Proposals {
 public:
  Proposals(const std::vector<Disturbance>& nominal, bool per_step)
      : nominal_(Proposal::Nominal(nominal)), per_step_(per_step), fitted_(per_step ? 0 : 1, nominal_) {}

  const Proposal& At(std::size_t step) const {
    if (!per_step_) return fitted_[0];
    return step < fitted_.size() ? fitted_[step] : nominal_;
  }

  // Refits to the elite episodes: mean and standard deviation of their values (per step, or
  // pooled over steps), smoothed toward the previous proposal, the deviation floored.
  void Fit(const std::vector<const Episode*>& elite, const CemParams& params) {
    const std::size_t dims = nominal_.mean.size();
    std::size_t steps = 0;
    for (const Episode* e : elite) steps = std::max(steps, e->actions.size());
    if (per_step_ && fitted_.size() < steps) fitted_.resize(steps, nominal_);
    for (std::size_t slot = 0; slot < fitted_.size(); ++slot) {
      for (std::size_t d = 0; d < dims; ++d) {
        double n = 0.0, sum = 0.0;
        ForEachValue(elite, slot, d, [&](double v) { n += 1.0; sum += v; });
        if (n == 0.0) continue;  // no elite episode reached this step: keep what it was
        const double mean = sum / n;
        double sq = 0.0;
        ForEachValue(elite, slot, d, [&](double v) { sq += (v - mean) * (v - mean); });
        const double stddev = std::sqrt(sq / n);
        Proposal& p = fitted_[slot];
        p.mean[d] = params.smoothing * mean + (1.0 - params.smoothing) * p.mean[d];
        p.stddev[d] = std::max(params.smoothing * stddev + (1.0 - params.smoothing) * p.stddev[d],
                               params.min_stddev * nominal_.stddev[d]);
      }
    }
  }

  const std::vector<Proposal>& fitted() const { return fitted_; }

 private:
  // The values of dimension `d` that proposal `slot` is fitted to.
  template <typename F>
  void ForEachValue(const std::vector<const Episode*>& elite, std::size_t slot, std::size_t d, F&& f) const {
    const std::size_t dims = nominal_.mean.size();
    for (const Episode* e : elite) {
      const std::size_t steps = e->actions.size();
      if (per_step_) {
        if (slot < steps) f(e->values[slot * dims + d]);
      } else {
        for (std::size_t t = 0; t < steps; ++t) f(e->values[t * dims + d]);
      }
    }
  }

  Proposal nominal_;
  bool per_step_;
  std::vector<Proposal> fitted_;
};

}  // namespace

SolverResult RunCem(Simulation& sim, const SolverConfig& config, std::vector<Proposal>* fitted) {
  config.Validate();
  if (!sim.AcceptsProposal())
    throw sim::InputError("ast", "solver", "cem", "the simulation does not sample under proposals");
  const std::vector<Disturbance> nominal = sim.Disturbances();
  const std::size_t dims = nominal.size();
  const CemParams& params = config.cem;
  Progress progress(config, sim);
  sim::Rng rng(config.seed, "ast.cem");
  sim.Reset(config.reset_seed);
  const std::shared_ptr<const SimState> start = sim.Save();
  Proposals proposals(nominal, params.per_step);
  const auto elite_count = static_cast<std::size_t>(
      std::max(1.0, std::ceil(params.elite_fraction * params.population)));

  std::vector<Episode> generation;
  generation.reserve(static_cast<std::size_t>(params.population));
  while (progress.BudgetLeft()) {
    Episode& e = generation.emplace_back();
    sim.Restore(*start);
    while (true) {
      const std::size_t t = e.actions.size();
      e.actions.push_back(rng.NextU64());
      const StepResult r = progress.Step(sim, e.actions.back(), &proposals.At(t));
      const std::span<const double> values = sim.LastDisturbance();
      if (values.size() != dims)
        throw sim::InputError("ast", "solver", "cem", "the simulation does not expose its last disturbance");
      e.values.insert(e.values.end(), values.begin(), values.end());
      e.log_likelihoods.push_back(r.log_likelihood);
      if (!progress.EndsEpisode(r, e.actions.size())) continue;
      e.event = r.event;
      e.distance = r.distance;
      e.log_likelihood = TotalLogLikelihood(e.log_likelihoods);
      if (r.event) {
        progress.RecordFailure(r.event_kind, e.log_likelihood, r.distance, [&] {
          Trace trace;
          trace.actions = e.actions;
          trace.log_likelihoods = e.log_likelihoods;
          for (std::size_t s = 0; s < e.actions.size(); ++s) trace.proposals.push_back(proposals.At(s));
          return trace;
        });
      }
      break;
    }
    progress.EndIteration();
    if (generation.size() < static_cast<std::size_t>(params.population)) continue;
    std::vector<const Episode*> ranked;
    for (const Episode& g : generation) ranked.push_back(&g);
    std::stable_sort(ranked.begin(), ranked.end(), [](const Episode* a, const Episode* b) { return Better(*a, *b); });
    ranked.resize(std::min(elite_count, ranked.size()));
    proposals.Fit(ranked, params);
    generation.clear();
  }
  if (fitted) *fitted = proposals.fitted();
  return progress.Result();
}

}  // namespace mldm::ast
