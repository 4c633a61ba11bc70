// Adaptive multilevel splitting (docs/ESTIMATE.md): runs of N particles pushed toward failure
// level by level, the particles at the lowest level killed and replaced by branches of the
// survivors at the step where they passed it; p = the product of the survival shares times
// the failing share. A particle's score is its best -distance so far, so the method holds for
// any distance. The number of runs is fixed before they run (given, or from a pilot); the
// estimate is their mean, with a bootstrap-t interval over them.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ast/estimation.h"
#include "sim/rng.h"
#include "sim/stats.h"

namespace mldm::ast::estimation {

namespace {

struct Particle {
  int system = 0;  // the system (layout) it runs in, inherited by its branches
  std::vector<std::uint64_t> actions;
  // score[t]: the best -distance within the first t steps (score[0] at the start): never
  // decreasing, whatever the distance does, and 0 once it has failed.
  std::vector<double> score;
  std::vector<std::pair<int, std::shared_ptr<const ast::SimState>>> snapshots;  // (step, state), increasing
  bool failed = false;
  bool done = false;  // the episode ended (failure, horizon or max_steps): never stepped again
  int kind = 0;
  double Final() const { return failed ? 0.0 : score.back(); }
};

struct AmsRun {
  double p = 0.0;
  std::vector<double> p_kind;
  std::vector<std::int64_t> failed_kind;  // final particles that failed, per kind
  std::vector<double> starts_system;  // particles started (initial and branched) per system
  std::int64_t steps = 0;
  int levels = 0;
  std::int64_t failed = 0;
  std::int64_t initial_failed = 0;  // initial particles (nominal episodes) that failed
  bool extinct = false;
  bool capped = false;  // stopped by ams_max_iterations before every particle failed
};

// Continues particle `p` (the simulation in its state after p.actions) to the end of its episode.
void Continue(ast::Simulation& sim, Particle& p, sim::Rng& rng, const EstimateConfig& c, const EstimateHooks& hooks,
              std::int64_t& steps) {
  if (p.done) return;
  p.done = true;  // however the loop below ends
  while (static_cast<int>(p.actions.size()) < c.max_steps && !Cancelled(hooks)) {
    const std::uint64_t a = rng.NextU64();
    const ast::StepResult r = sim.Step(a);
    ++steps;
    if (hooks.live_steps) hooks.live_steps->fetch_add(1, std::memory_order_relaxed);
    p.actions.push_back(a);
    // A distance of 0 is a failure (ast::Simulation's contract): without an event it would end
    // the run as if the particle had failed, and the estimate would be wrong without a sign.
    if (!r.event && !(r.distance > 0.0))
      throw std::runtime_error("splitting: the system reported a distance of " + std::to_string(r.distance) +
                               " without a failure; its distance must stay above 0 until a failure (ast::Simulation)");
    p.score.push_back(r.event ? 0.0 : std::max(p.score.back(), -r.distance));
    if (static_cast<int>(p.actions.size()) % c.ams_snapshot_every == 0) p.snapshots.emplace_back(static_cast<int>(p.actions.size()), sim.Save());
    if (r.event) {
      p.failed = true;
      p.kind = r.event_kind;
      return;
    }
    if (r.done) return;
  }
}

void EncodeRun(Bytes& b, const AmsRun& r) {
  b.Put(r.p);
  b.Put(r.p_kind);
  b.Put<std::uint64_t>(r.failed_kind.size());
  for (const std::int64_t f : r.failed_kind) b.Put(f);
  b.Put(r.starts_system);
  b.Put(r.steps);
  b.Put(r.levels);
  b.Put(r.failed);
  b.Put(r.initial_failed);
  b.Put<std::uint8_t>(r.extinct);
  b.Put<std::uint8_t>(r.capped);
}

AmsRun DecodeRun(Reader& r) {
  AmsRun a;
  a.p = r.Get<double>();
  a.p_kind = r.GetVector();
  // At most one count a kind: a longer list is damage (the check below refuses it).
  const std::uint64_t kinds = r.Get<std::uint64_t>();
  a.failed_kind.resize(static_cast<std::size_t>(std::min<std::uint64_t>(kinds, a.p_kind.size() + 1)));
  for (auto& f : a.failed_kind) f = r.Get<std::int64_t>();
  a.starts_system = r.GetVector();
  a.steps = r.Get<std::int64_t>();
  a.levels = r.Get<int>();
  a.failed = r.Get<std::int64_t>();
  a.initial_failed = r.Get<std::int64_t>();
  a.extinct = r.Get<std::uint8_t>() != 0;
  a.capped = r.Get<std::uint8_t>() != 0;
  return a;
}

// One splitting run; given up (its result meaningless) when cancelled. Particle i starts where
// Workers::StartOf says for a seed of its own, in system `stratum` if it is >= 0.
AmsRun RunAms(Workers& workers, std::uint64_t seed, int n, int stratum, const EstimateConfig& c, std::size_t kinds,
              const EstimateHooks& hooks) {
  Workers::Worker& w = workers.Local();
  sim::Rng rng(seed);
  const auto systems = static_cast<std::size_t>(workers.systems());
  AmsRun run;
  run.p_kind.assign(kinds, 0.0);
  run.failed_kind.assign(kinds, 0);
  run.starts_system.assign(systems, 0.0);
  const std::uint64_t starts = sim::SplitSeed(seed, "particles");
  std::vector<Particle> ps(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < ps.size(); ++i) {
    Particle& p = ps[i];
    Start start = workers.StartOf(starts ^ sim::Mix64(i));
    if (stratum >= 0) start.system = stratum;  // a run of one stratum: every particle in its system
    ast::Simulation& sim = workers.Begin(w, start);
    p.system = start.system;
    run.starts_system[static_cast<std::size_t>(p.system)] += 1.0;
    p.score.push_back(-sim.Distance());
    p.snapshots.emplace_back(0, sim.Save());
    Continue(sim, p, rng, c, hooks, run.steps);
    run.initial_failed += p.failed;
  }
  double prod = 1.0;
  for (int it = 0; !Cancelled(hooks); ++it) {
    double level = kInf;
    for (const auto& p : ps) level = std::min(level, p.Final());
    if (level >= 0.0) break;  // every particle failed
    if (it == c.ams_max_iterations) {
      run.capped = true;
      break;
    }
    std::vector<std::size_t> killed, alive;
    for (std::size_t i = 0; i < ps.size(); ++i) (ps[i].Final() <= level ? killed : alive).push_back(i);
    if (alive.empty()) {
      run.extinct = true;
      prod = 0.0;
      break;
    }
    prod *= static_cast<double>(alive.size()) / n;
    ++run.levels;
    // The survivors are not touched while the killed are replaced: no copy of them is needed.
    for (std::size_t i : killed) {
      const Particle& src = ps[alive[rng.Below(alive.size())]];
      // The first step at which the survivor's score exceeds the level: branch there.
      std::size_t tau = 0;
      while (src.score[tau] <= level) ++tau;
      Particle p;
      p.system = src.system;
      run.starts_system[static_cast<std::size_t>(p.system)] += 1.0;
      ast::Simulation& sim = workers.Sim(w, p.system);
      p.actions.assign(src.actions.begin(), src.actions.begin() + static_cast<std::ptrdiff_t>(tau));
      p.score.assign(src.score.begin(), src.score.begin() + static_cast<std::ptrdiff_t>(tau) + 1);
      for (const auto& s : src.snapshots)
        if (s.first <= static_cast<int>(tau)) p.snapshots.push_back(s);
      const auto& from = p.snapshots.back();
      sim.Restore(*from.second);
      for (std::size_t t = static_cast<std::size_t>(from.first); t < tau; ++t) {
        sim.Step(p.actions[t]);  // replay to the branch point
        ++run.steps;
      }
      if (hooks.live_steps) hooks.live_steps->fetch_add(static_cast<std::int64_t>(tau) - from.first, std::memory_order_relaxed);
      if (tau == src.actions.size()) {
        // The survivor passed the level only at its last step: the clone is the survivor (its
        // episode has ended; stepping on would go beyond the horizon).
        p.failed = src.failed;
        p.kind = src.kind;
        p.done = true;
      } else {
        Continue(sim, p, rng, c, hooks, run.steps);
      }
      ps[i] = std::move(p);
    }
  }
  for (const auto& p : ps)
    if (p.failed) {
      ++run.failed;
      ++run.failed_kind[static_cast<std::size_t>(p.kind)];
      run.p_kind[static_cast<std::size_t>(p.kind)] += prod / n;
    }
  run.p = prod * static_cast<double>(run.failed) / n;
  return run;
}

// Runs grouped by stratum (the system all of a run's particles start in; one stratum when the
// runs are not stratified). The estimate is the mean over strata of each stratum's mean run,
// strata weighted equally (the systems are equally likely), and its standard error
// sqrt(sum_l s_l^2 / n_l) / L.
struct Strata {
  std::vector<std::vector<double>> x;
  std::pair<double, double> MeanSe() const { return MeanSe([&](std::size_t l, std::size_t i) { return x[l][i]; }); }
  template <typename Value>
  std::pair<double, double> MeanSe(Value value) const {
    const double strata = static_cast<double>(x.size());
    double m = 0.0, v = 0.0;
    for (std::size_t l = 0; l < x.size(); ++l) {
      const double n = static_cast<double>(x[l].size());
      double ml = 0.0, vl = 0.0;
      for (std::size_t i = 0; i < x[l].size(); ++i) ml += value(l, i);
      ml /= n;
      for (std::size_t i = 0; i < x[l].size(); ++i) vl += (value(l, i) - ml) * (value(l, i) - ml);
      m += ml / strata;
      v += (n > 1.0 ? vl / (n - 1.0) / n : kInf) / (strata * strata);
    }
    return {m, std::sqrt(v)};
  }
};

// The bootstrap-t interval of the stratified mean at `level` (Efron and Tibshirani 1993,
// ch. 12): resamples of the runs, within each stratum, give the distribution of the
// studentized mean (m* - m) / se*, whose quantiles set the ends m - t_hi se and m - t_lo se.
// Right-skewed runs (a few large, many small) give a long upper end, where a Student-t interval
// is symmetric. The resamples are drawn from `seed`, the same for every series of one estimate.
std::pair<double, double> BootstrapT(const Strata& s, double level, int resamples, std::uint64_t seed) {
  const auto [m, se] = s.MeanSe();
  if (!(se > 0.0) || !std::isfinite(se)) return {m, m};
  sim::Rng rng(seed);
  std::vector<double> t;
  std::vector<std::vector<std::size_t>> idx(s.x.size());
  for (std::size_t l = 0; l < s.x.size(); ++l) idx[l].resize(s.x[l].size());
  for (int b = 0; b < resamples; ++b) {
    for (std::size_t l = 0; l < s.x.size(); ++l)
      for (auto& k : idx[l]) k = static_cast<std::size_t>(rng.Below(s.x[l].size()));
    const auto [mb, seb] = s.MeanSe([&](std::size_t l, std::size_t i) { return s.x[l][idx[l][i]]; });
    // A resample without spread (all zeros, say, when few runs saw a failure) has a
    // studentized mean of 0 if it is the mean, else an infinite one: the limit, which keeps the
    // interval honest (with one failing run among ten, its upper end is 1).
    if (seb > 0.0) t.push_back((mb - m) / seb);
    else t.push_back(mb == m ? 0.0 : mb > m ? kInf : -kInf);
  }
  std::sort(t.begin(), t.end());
  auto quantile = [&](double q) {
    const double at = q * static_cast<double>(t.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(at));
    const std::size_t hi = std::min(lo + 1, t.size() - 1);
    if (!std::isfinite(t[lo]) || !std::isfinite(t[hi])) return at - static_cast<double>(lo) < 0.5 ? t[lo] : t[hi];
    return t[lo] + (at - static_cast<double>(lo)) * (t[hi] - t[lo]);
  };
  const double a = 1.0 - level;
  return {m - quantile(1.0 - a / 2.0) * se, m - quantile(a / 2.0) * se};
}

}  // namespace

Estimate Splitting(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<std::string>& kinds) {
  Estimate e;
  e.method = "ams";
  e.probability_of = ProbabilityOf(c, workers.systems());
  const std::int64_t batch = std::max<std::int64_t>(2, runner.Concurrency());
  // Over several systems the runs are stratified: run j starts every particle in system
  // j mod L, and the estimate is the mean of the systems' estimates. A run over all systems
  // at once would spend its particles wherever failure looks near, and lose a system whose
  // failures look far until they happen.
  const int strata = workers.systems();
  std::int64_t steps = 0, failed = 0, episodes = 0;
  // Runs 0, ..., count - 1 of `particles` from `base`, in batches; false once cancelled.
  // A run read back from a journal must fit this estimate's arrays.
  const auto check = [&](const AmsRun& r) -> const char* {
    if (r.p_kind.size() != kinds.size() || r.failed_kind.size() != kinds.size() || r.starts_system.size() != static_cast<std::size_t>(strata)) return "has arrays of the wrong size";
    if (!(r.p >= 0.0 && r.p <= 1.0) || r.steps < 0 || r.failed < 0 || r.failed > c.ams_particles || r.initial_failed < 0 ||
        r.initial_failed > c.ams_particles || r.levels < 0)
      return "has a probability or count out of range";
    for (double v : r.p_kind)
      if (!(v >= 0.0 && v <= 1.0)) return "has a probability out of range";
    std::int64_t failed_kinds = 0;
    for (const std::int64_t f : r.failed_kind) {
      if (f < 0 || f > r.failed) return "has a count out of range";
      failed_kinds += f;
    }
    if (failed_kinds != r.failed) return "has failure counts that do not add up";
    for (double v : r.starts_system)
      if (!(v >= 0.0 && v <= 1e15)) return "has a count out of range";
    return nullptr;
  };
  auto run_all = [&](std::uint64_t base, std::int64_t count, int particles, bool stratified, const char* stage,
                     std::vector<AmsRun>& out) {
    runner.BeginStage();
    for (std::int64_t i = 0; i < count; i += batch) {
      std::vector<AmsRun> got;
      const auto run = [&](std::int64_t j) {
        const int stratum = stratified && strata > 1 ? static_cast<int>(j % strata) : -1;
        return RunAms(workers, base ^ sim::Mix64(static_cast<std::uint64_t>(j)), particles, stratum, c, kinds.size(), runner.hooks());
      };
      if (!runner.Map(i, std::min(batch, count - i), run, EncodeRun, DecodeRun, check, got)) return false;
      for (auto& r : got) {
        steps += r.steps;
        failed += r.failed;
        for (const double started : r.starts_system) episodes += static_cast<std::int64_t>(started);
        out.push_back(std::move(r));
      }
      runner.Report(stage, steps, episodes, static_cast<std::int64_t>(out.size()), failed, count);
    }
    return true;
  };
  // The number of runs, fixed before they run: given, or what the budget left after a pilot
  // pays for. The pilot is kPilotRuns runs of a tenth of the particles (a run's cost grows
  // about in proportion to its particles: each is run once and branched about -ln p times);
  // its runs are not in the estimate, since their costs chose the number of runs and a run's
  // cost is correlated with its estimate. Stratified, the number is a multiple of the systems,
  // at least two runs each (a stratum's variance needs two).
  std::int64_t runs_wanted = c.ams_runs;
  if (runs_wanted == 0) {
    constexpr std::int64_t kPilotRuns = 4;
    const int pilot_particles = std::max(2, c.ams_particles / 10);
    std::vector<AmsRun> pilot;
    if (!run_all(sim::SplitSeed(c.seed, "ams-pilot"), kPilotRuns, pilot_particles, false, "pilot", pilot))
      return NoEstimate(e, kinds, runner);
    e.pilot_runs = static_cast<std::int64_t>(pilot.size());
    e.pilot_steps = steps;
    const double cost = static_cast<double>(steps) / static_cast<double>(pilot.size()) * c.ams_particles / pilot_particles;
    const double left = static_cast<double>(std::max<std::int64_t>(0, c.budget.sim_steps - steps));
    runs_wanted = std::max<std::int64_t>(2, std::llround(left / std::max(1.0, cost)));
    if (left < 2.0 * cost)
      e.warnings.push_back("the budget left after the pilot (" + std::to_string(e.pilot_steps) +
                           " steps) pays for fewer than 2 splitting runs; 2 are run");
    failed = 0;
    episodes = 0;
  }
  if (strata > 1) {
    const std::int64_t l = strata;
    const std::int64_t rounded = std::max<std::int64_t>(2 * l, (runs_wanted + l - 1) / l * l);
    if (rounded != runs_wanted)
      e.warnings.push_back("splitting runs: " + std::to_string(rounded) + " (a multiple of the " + std::to_string(strata) +
                           " systems, at least two each), not " + std::to_string(runs_wanted));
    runs_wanted = rounded;
  }
  std::vector<AmsRun> runs;
  const bool complete = run_all(sim::SplitSeed(c.seed, "ams"), runs_wanted, c.ams_particles, true, "runs", runs);
  // Interrupted, the estimate is over whole rounds of the strata (every system as often).
  if (!complete && strata > 1) runs.resize(runs.size() / static_cast<std::size_t>(strata) * static_cast<std::size_t>(strata));
  if (runs.empty()) return NoEstimate(e, kinds, runner);
  e.sim_steps = steps;
  e.runs = static_cast<std::int64_t>(runs.size());
  const double n = static_cast<double>(runs.size());
  const auto systems = static_cast<std::size_t>(strata);
  auto stratum_of = [&](std::size_t j) { return strata > 1 ? j % systems : 0; };
  auto series = [&](auto value) {
    Strata st;
    st.x.resize(strata > 1 ? systems : 1);
    for (std::size_t j = 0; j < runs.size(); ++j) st.x[stratum_of(j)].push_back(value(runs[j]));
    return st;
  };
  std::int64_t initial_failed = 0, capped = 0;
  e.starts_by_system.assign(systems, 0);
  for (const auto& r : runs) {
    e.failures += r.failed;
    e.levels += r.levels / n;
    e.extinct_runs += r.extinct;
    initial_failed += r.initial_failed;
    capped += r.capped;
    for (std::size_t l = 0; l < systems; ++l) e.starts_by_system[l] += static_cast<std::int64_t>(r.starts_system[l]);
  }
  for (const std::int64_t s : e.starts_by_system) e.episodes += s;
  const Strata overall = series([](const AmsRun& r) { return r.p; });
  std::tie(e.p, e.std_error) = overall.MeanSe();
  if (runs.size() < 2) e.std_error = kInf;
  e.p_by_system.assign(systems, 0.0);
  for (std::size_t l = 0; l < overall.x.size(); ++l)
    e.p_by_system[l] = std::accumulate(overall.x[l].begin(), overall.x[l].end(), 0.0) / static_cast<double>(overall.x[l].size());
  const std::uint64_t resampling = sim::SplitSeed(c.seed, "bootstrap");
  // No failing particle in any run: the runs' initial particles are nominal episodes (in
  // equal numbers per system when stratified), none of which failed, and their exact binomial
  // bound is the interval's upper end.
  const BinomialInterval initial = ClopperPearson(initial_failed, e.runs * c.ams_particles, c.level);
  auto interval = [&](const Strata& x, double mean) -> std::pair<double, double> {
    if (runs.size() < 2) return {0.0, 1.0};
    if (mean == 0.0) return {0.0, initial.hi};
    const auto [lo, hi] = BootstrapT(x, c.level, c.ams_bootstrap, resampling);
    return {std::clamp(lo, 0.0, 1.0), std::clamp(hi, 0.0, 1.0)};
  };
  std::tie(e.ci_low, e.ci_high) = interval(overall, e.p);
  const double particles = static_cast<double>(c.ams_particles);
  auto ideal = [&](double p) { return p > 0.0 && p < 1.0 ? std::sqrt(-std::log(p) / particles) : 0.0; };
  // A run's relative standard deviation: the estimate's relative error times sqrt(runs).
  auto run_rel_sd = [&](double m, double se) { return m > 0.0 && std::isfinite(se) ? se / m * std::sqrt(n) : kInf; };
  e.run_rel_sd = run_rel_sd(e.p, e.std_error);
  e.ideal_run_rel_sd = ideal(e.p);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const Strata x = series([k](const AmsRun& r) { return r.p_kind[k]; });
    KindEstimate ke;
    double se = 0.0;
    std::tie(ke.p, se) = x.MeanSe();
    std::tie(ke.ci_low, ke.ci_high) = interval(x, ke.p);
    for (const auto& r : runs) ke.failures += r.failed_kind[k];
    ke.run_rel_sd = run_rel_sd(ke.p, se);
    ke.ideal_run_rel_sd = ideal(ke.p);
    e.by_kind[kinds[k]] = ke;
  }
  if (runs.size() < 10)
    e.warnings.push_back("only " + std::to_string(runs.size()) +
                         " splitting runs: the interval over them is rough; give more runs (--runs) or a larger budget");
  if (e.extinct_runs > 0)
    e.warnings.push_back(std::to_string(e.extinct_runs) + " of " + std::to_string(runs.size()) +
                         " splitting runs died out (every particle tied at the lowest level): they count as 0, which is "
                         "unbiased but widens the spread");
  if (capped > 0)
    e.warnings.push_back(std::to_string(capped) + " splitting runs stopped at ams_max_iterations before every particle failed: "
                         "their estimates are too low");
  Finish(e, runner);
  return e;
}

}  // namespace mldm::ast::estimation
