#include "ast/estimation.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "sim/rng.h"

namespace mldm::ast::estimation {

void EncodeMixture(Bytes& b, const Mixture& m) {
  b.Put(m.weight);
  b.Put<std::uint64_t>(m.component.size());
  for (const auto& c : m.component) {
    b.Put<std::uint8_t>(c.has_value());
    if (c) {
      b.Put(c->mean);
      b.Put(c->stddev);
    }
  }
}

Mixture DecodeMixture(Reader& r) {
  Mixture m;
  m.weight = r.GetVector();
  const std::uint64_t n = r.Get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    if (!r.Get<std::uint8_t>()) {
      m.component.push_back(std::nullopt);
      continue;
    }
    ast::Proposal q;
    q.mean = r.GetVector();
    q.stddev = r.GetVector();
    m.component.push_back(std::move(q));
  }
  return m;
}

void EncodeEpisode(Bytes& b, const Episode& e) {
  b.Put<std::uint8_t>(e.failed);
  b.Put(e.kind);
  b.Put(e.system);
  b.Put(e.steps);
  b.Put(e.log_w);
  b.Put(e.score);
  b.Put(e.sum);
  b.Put(e.sum_sq);
}

Episode DecodeEpisode(Reader& r) {
  Episode e;
  e.failed = r.Get<std::uint8_t>() != 0;
  e.kind = r.Get<int>();
  e.system = r.Get<int>();
  e.steps = r.Get<std::int64_t>();
  e.log_w = r.Get<double>();
  e.score = r.Get<double>();
  e.sum = r.GetVector();
  e.sum_sq = r.GetVector();
  return e;
}

const char* EpisodeShape::operator()(const Episode& e) const {
  if (e.system < 0 || e.system >= systems) return "names a system the estimate does not have";
  if (e.failed && (e.kind < 0 || static_cast<std::size_t>(e.kind) >= kinds)) return "names a failure kind the system does not have";
  if (e.steps < 1 || e.steps > max_steps) return "has a number of steps outside [1, max_steps]";
  if (e.sum.size() != e.sum_sq.size() || e.sum.size() != (sums ? dims : 0)) return "has sums of the wrong size";
  if (std::isnan(e.log_w) || std::isnan(e.score) || e.score > 0.0) return "has a weight or score that is not a number";
  return nullptr;
}

double LogSumExp(const std::vector<double>& v) {
  double m = -kInf;
  for (double x : v) m = std::max(m, x);
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (double x : v) s += std::exp(x - m);
  return m + std::log(s);
}

Episode RunEpisode(Workers& workers, std::uint64_t seed, const Mixture* mixture, int max_steps,
                   const std::vector<ast::Disturbance>& nominal, const EstimateHooks& hooks) {
  const Start start = workers.StartOf(seed);
  ast::Simulation& sim = workers.Begin(workers.Local(), start);
  sim::Rng rng(seed);
  Episode e;
  e.system = start.system;
  const std::size_t dims = nominal.size();
  int comp = -1;
  std::vector<double> log_q;
  std::vector<double> log_weight;
  if (mixture) {
    e.sum.assign(dims, 0.0);
    e.sum_sq.assign(dims, 0.0);
    const double u = rng.Uniform();
    double acc = 0.0;
    comp = static_cast<int>(mixture->weight.size()) - 1;
    for (std::size_t j = 0; j < mixture->weight.size(); ++j) {
      acc += mixture->weight[j];
      if (u < acc) {
        comp = static_cast<int>(j);
        break;
      }
    }
    log_q.assign(mixture->weight.size(), 0.0);
    for (std::size_t j = 0; j < mixture->weight.size(); ++j) log_weight.push_back(std::log(mixture->weight[j]));
  }
  double log_p = 0.0;
  for (int t = 0; t < max_steps && !Cancelled(hooks); ++t) {
    const std::uint64_t a = rng.NextU64();
    ast::StepResult r;
    if (mixture && mixture->component[static_cast<std::size_t>(comp)]) r = sim.StepUnder(a, *mixture->component[static_cast<std::size_t>(comp)]);
    else r = sim.Step(a);
    ++e.steps;
    log_p += r.SampleLogDensity();
    if (mixture) {
      const std::span<const double> x = sim.LastDisturbance();
      // Every value of the step is needed for its weight: a system that reports another number
      // of values than it declares disturbances cannot be importance-sampled.
      if (x.size() != dims)
        throw std::runtime_error("importance sampling: the system's LastDisturbance() gave " + std::to_string(x.size()) +
                                 " values for the " + std::to_string(dims) + " disturbances its Disturbances() declares");
      for (std::size_t i = 0; i < dims; ++i) {
        e.sum[i] += x[i];
        e.sum_sq[i] += x[i] * x[i];
      }
      for (std::size_t j = 0; j < mixture->component.size(); ++j) {
        const auto& q = mixture->component[j];
        double l = 0.0;
        if (q) {
          for (std::size_t i = 0; i < dims; ++i) l += ast::NormalLogDensity(x[i], q->mean[i], q->stddev[i]);
        } else {
          l = r.SampleLogDensity();
        }
        log_q[j] += l;
      }
    }
    if (r.event) {
      e.failed = true;
      e.kind = r.event_kind;
    }
    if (r.event || r.done) {
      e.score = -r.distance;
      break;
    }
    e.score = -r.distance;
  }
  if (hooks.live_steps) hooks.live_steps->fetch_add(e.steps, std::memory_order_relaxed);
  if (e.failed) e.score = 0.0;
  if (mixture) {
    std::vector<double> terms(log_q.size());
    for (std::size_t j = 0; j < log_q.size(); ++j) terms[j] = log_weight[j] + log_q[j];
    e.log_w = log_p - LogSumExp(terms);
  }
  return e;
}

void BySystem(Estimate& e, const std::vector<Episode>& eps, int systems, const std::vector<double>* weights) {
  e.starts_by_system.assign(static_cast<std::size_t>(systems), 0);
  std::vector<double> sum(static_cast<std::size_t>(systems), 0.0);
  for (std::size_t i = 0; i < eps.size(); ++i) {
    const auto l = static_cast<std::size_t>(eps[i].system);
    ++e.starts_by_system[l];
    if (eps[i].failed) sum[l] += weights ? (*weights)[i] : 1.0;
  }
  e.p_by_system.assign(static_cast<std::size_t>(systems), 0.0);
  for (std::size_t l = 0; l < sum.size(); ++l)
    if (e.starts_by_system[l] > 0) e.p_by_system[l] = sum[l] / static_cast<double>(e.starts_by_system[l]);
}

std::int64_t Steps(const std::vector<Episode>& eps) {
  std::int64_t s = 0;
  for (const auto& e : eps) s += e.steps;
  return s;
}

void Finish(Estimate& e, const Runner& runner) {
  e.rel_error = e.p > 0.0 ? e.std_error / e.p : kInf;
  e.interrupted = runner.stopped();
  if (e.interrupted) e.warnings.push_back("interrupted: the estimate is over the " + std::to_string(e.sim_steps) +
                                          " simulator steps finished, not the whole budget");
}

std::string ProbabilityOf(const EstimateConfig& c, int systems) {
  std::string s = "P(a failure before the episode ends, at its horizon or after " + std::to_string(c.max_steps) +
                  " steps) under the nominal disturbances, ";
  s += c.reset_seed ? "given the system's reset seed " + std::to_string(*c.reset_seed)
                    : "over the system's own randomness (a reset seed drawn per episode)";
  if (systems > 1) s += ", over " + std::to_string(systems) + " systems (layouts) drawn uniformly";
  return s;
}

Estimate NoEstimate(Estimate e, const std::vector<std::string>& kinds, const Runner& runner) {
  e.p = e.ci_low = 0.0;
  e.std_error = e.ci_high = 1.0;
  for (const auto& k : kinds) e.by_kind[k] = {0.0, 0.0, 1.0, 0};
  Finish(e, runner);
  return e;
}

}  // namespace mldm::ast::estimation
