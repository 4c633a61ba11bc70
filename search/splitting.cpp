// Adaptive multilevel splitting (docs/ESTIMATE.md): runs of N particles pushed toward failure
// level by level, the particles at the lowest level killed and replaced by branches of the
// survivors at the step where they passed it; p = the product of the survival shares times
// the failing share. Runs are repeated to the budget and averaged.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

#include "search/estimation.h"
#include "sim/rng.h"
#include "sim/stats.h"

namespace mldm::search::estimation {

namespace {

struct Particle {
  std::vector<std::uint64_t> actions;
  std::vector<double> score;  // score[t]: -distance after t steps (score[0] after Reset)
  std::vector<std::pair<int, std::shared_ptr<const ast::SimState>>> snapshots;  // (step, state), increasing
  bool failed = false;
  bool done = false;  // the episode ended (failure, horizon or max_steps): never stepped again
  int kind = 0;
  double Final() const { return failed ? 0.0 : score.back(); }
};

struct AmsRun {
  double p = 0.0;
  std::vector<double> p_kind;
  std::int64_t steps = 0;
  int levels = 0;
  std::int64_t failed = 0;
  bool extinct = false;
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
    p.score.push_back(r.event ? 0.0 : -r.distance);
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
  b.Put(r.steps);
  b.Put(r.levels);
  b.Put(r.failed);
  b.Put<std::uint8_t>(r.extinct);
}

AmsRun DecodeRun(Reader& r) {
  AmsRun a;
  a.p = r.Get<double>();
  a.p_kind = r.GetVector();
  a.steps = r.Get<std::int64_t>();
  a.levels = r.Get<int>();
  a.failed = r.Get<std::int64_t>();
  a.extinct = r.Get<std::uint8_t>() != 0;
  return a;
}

// One splitting run; given up (its result meaningless) when cancelled.
AmsRun RunAms(Workers::Worker& w, std::uint64_t seed, const EstimateConfig& c, std::size_t kinds, const EstimateHooks& hooks) {
  ast::Simulation& sim = *w.sim;
  sim::Rng rng(seed);
  const int n = c.ams_particles;
  AmsRun run;
  run.p_kind.assign(kinds, 0.0);
  sim.Restore(*w.root);
  const double s0 = -sim.Distance();
  std::vector<Particle> ps(static_cast<std::size_t>(n));
  for (auto& p : ps) {
    sim.Restore(*w.root);
    p.score.push_back(s0);
    p.snapshots.emplace_back(0, w.root);
    Continue(sim, p, rng, c, hooks, run.steps);
  }
  double prod = 1.0;
  for (int it = 0; it < c.ams_max_iterations && !Cancelled(hooks); ++it) {
    double level = kInf;
    for (const auto& p : ps) level = std::min(level, p.Final());
    if (level >= 0.0) break;  // every particle failed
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
      run.p_kind[static_cast<std::size_t>(p.kind)] += prod / n;
    }
  run.p = prod * static_cast<double>(run.failed) / n;
  return run;
}

}  // namespace

Estimate Splitting(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<std::string>& kinds) {
  Estimate e;
  e.method = "ams";
  std::vector<AmsRun> runs;
  std::int64_t steps = 0, failed = 0;
  const std::uint64_t base = sim::SplitSeed(c.seed, "ams");
  const std::int64_t batch = std::max<std::int64_t>(2, runner.Concurrency());
  for (std::int64_t i = 0; steps < c.budget_steps; i += batch) {
    std::vector<AmsRun> got;
    const auto run = [&](std::int64_t j) {
      return RunAms(workers.Local(), base ^ sim::Mix64(static_cast<std::uint64_t>(j)), c, kinds.size(), runner.hooks());
    };
    if (!runner.Map(i, batch, run, EncodeRun, DecodeRun, got)) break;
    for (auto& r : got) {
      if (steps >= c.budget_steps) break;
      steps += r.steps;
      failed += r.failed;
      runs.push_back(std::move(r));
    }
    runner.Report("runs", steps, static_cast<std::int64_t>(runs.size()), failed);
  }
  if (runs.empty()) return NoEstimate(e, kinds, runner);
  e.sim_steps = steps;
  e.episodes = static_cast<std::int64_t>(runs.size());
  const double n = static_cast<double>(runs.size());
  std::vector<double> ps;
  for (const auto& r : runs) {
    ps.push_back(r.p);
    e.failures += r.failed;
    e.levels += r.levels / n;
  }
  e.p = std::accumulate(ps.begin(), ps.end(), 0.0) / n;
  double var = 0.0;
  for (double p : ps) var += (p - e.p) * (p - e.p);
  const double t = runs.size() > 1 ? sim::StudentTQuantile(0.5 + c.level / 2.0, n - 1.0) : kInf;
  e.std_error = runs.size() > 1 ? std::sqrt(var / (n - 1.0) / n) : kInf;
  e.ci_low = std::max(0.0, e.p - t * e.std_error);
  e.ci_high = std::min(1.0, e.p + t * e.std_error);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    double m = 0.0, v = 0.0;
    std::int64_t f = 0;
    for (const auto& r : runs) m += r.p_kind[k] / n;
    for (const auto& r : runs) {
      v += (r.p_kind[k] - m) * (r.p_kind[k] - m);
      f += r.p_kind[k] > 0.0;
    }
    const double se = runs.size() > 1 ? std::sqrt(v / (n - 1.0) / n) : kInf;
    e.by_kind[kinds[k]] = {m, std::max(0.0, m - t * se), std::min(1.0, m + t * se), f};
  }
  if (runs.size() < 2) e.warnings.push_back("one splitting run only: no variance estimate; give a larger budget");
  int extinct = 0;
  for (const auto& r : runs) extinct += r.extinct;
  if (extinct > 0) e.warnings.push_back(std::to_string(extinct) + " of " + std::to_string(runs.size()) +
                                        " splitting runs died out (every particle tied at the lowest level)");
  Finish(e, runner);
  return e;
}

}  // namespace mldm::search::estimation
