#include "search/estimate.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <type_traits>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/enumerable_thread_specific.h>

#include "ast/disturbance.h"
#include "sim/input.h"
#include "sim/rng.h"
#include "sim/stats.h"

namespace mldm::search {

void EstimateConfig::Validate() const {
  auto bad = [](const std::string& field, const std::string& value, const std::string& why) {
    throw sim::InputError("estimate", field, value, why);
  };
  if (method != "mc" && method != "is" && method != "ams") bad("method", method, "expected mc, is or ams");
  if (budget_steps < 1) bad("budget", std::to_string(budget_steps), "must be at least 1 simulator step");
  if (threads < 0) bad("threads", std::to_string(threads), "must be >= 0");
  if (max_steps < 1) bad("max_steps", std::to_string(max_steps), "must be >= 1");
  if (!(level > 0.0 && level < 1.0)) bad("level", std::to_string(level), "must be in (0, 1)");
  if (ce_population < 2) bad("ce_population", std::to_string(ce_population), "must be >= 2");
  if (!(ce_elite > 0.0 && ce_elite < 1.0)) bad("ce_elite", std::to_string(ce_elite), "must be in (0, 1)");
  if (ce_iterations < 1) bad("ce_iterations", std::to_string(ce_iterations), "must be >= 1");
  if (!(ce_budget_share > 0.0 && ce_budget_share < 1.0)) bad("ce_budget_share", std::to_string(ce_budget_share), "must be in (0, 1)");
  if (mixture < 1) bad("mixture", std::to_string(mixture), "must be >= 1");
  if (!(defensive >= 0.0 && defensive < 1.0)) bad("defensive", std::to_string(defensive), "must be in [0, 1)");
  if (!(min_stddev > 0.0)) bad("min_stddev", std::to_string(min_stddev), "must be > 0");
  if (ams_particles < 2) bad("ams_particles", std::to_string(ams_particles), "must be >= 2");
  if (ams_snapshot_every < 1) bad("ams_snapshot_every", std::to_string(ams_snapshot_every), "must be >= 1");
  if (ams_max_iterations < 1) bad("ams_max_iterations", std::to_string(ams_max_iterations), "must be >= 1");
}

BinomialInterval ClopperPearson(std::int64_t k, std::int64_t n, double level) {
  BinomialInterval r;
  if (n <= 0) return r;
  const double a = 1.0 - level;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  if (k == 0) {
    r.lo = 0.0;
    r.hi = 1.0 - std::pow(a, 1.0 / dn);  // one-sided: no failure seen
    return r;
  }
  r.lo = sim::InverseRegularizedIncompleteBeta(dk, dn - dk + 1.0, a / 2.0);
  r.hi = k == n ? 1.0 : sim::InverseRegularizedIncompleteBeta(dk + 1.0, dn - dk, 1.0 - a / 2.0);
  return r;
}

double Walk1dExactFailureProbability(double start, double threshold, int horizon, double sigma, int cells_per_sigma) {
  if (std::fabs(start) >= threshold) return 1.0;
  const double h = sigma / cells_per_sigma;
  const int n = static_cast<int>(std::ceil(2.0 * threshold / h));
  const double hh = 2.0 * threshold / n;  // cells tile (-threshold, threshold) exactly
  auto x = [&](int k) { return -threshold + (k + 0.5) * hh; };
  auto phi = [&](double d) { return std::exp(-0.5 * d * d / (sigma * sigma)) / (sigma * std::sqrt(2.0 * std::numbers::pi)); };
  // After the first step: the step's density itself, where the walk is still inside.
  std::vector<double> f(static_cast<std::size_t>(n)), g(f.size());
  for (int k = 0; k < n; ++k) f[static_cast<std::size_t>(k)] = phi(x(k) - start);
  const int reach = std::min(n, static_cast<int>(std::ceil(9.0 * sigma / hh)));
  std::vector<double> kernel(static_cast<std::size_t>(reach) + 1);
  for (int d = 0; d <= reach; ++d) kernel[static_cast<std::size_t>(d)] = phi(d * hh) * hh;
  for (int t = 2; t <= horizon; ++t) {
    for (int k = 0; k < n; ++k) {
      double s = 0.0;
      const int lo = std::max(0, k - reach), hi = std::min(n - 1, k + reach);
      for (int m = lo; m <= hi; ++m) s += f[static_cast<std::size_t>(m)] * kernel[static_cast<std::size_t>(std::abs(k - m))];
      g[static_cast<std::size_t>(k)] = s;
    }
    f.swap(g);
  }
  double survive = 0.0;
  for (double v : f) survive += v * hh;
  return std::clamp(1.0 - survive, 0.0, 1.0);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One simulation per worker thread, reset once; episodes start from its snapshot.
class Workers {
 public:
  Workers(const SimulationFactory& factory, std::uint64_t reset_seed)
      : local_([&factory, reset_seed] {
          Worker w;
          w.sim = factory();
          w.sim->Reset(reset_seed);
          w.root = w.sim->Save();
          return w;
        }) {}
  struct Worker {
    std::unique_ptr<ast::Simulation> sim;
    std::shared_ptr<const ast::SimState> root;
  };
  Worker& Local() { return local_.local(); }

 private:
  tbb::enumerable_thread_specific<Worker> local_;
};

bool Cancelled(const EstimateHooks& h) { return h.cancel && h.cancel->load(std::memory_order_relaxed); }

// Results as bytes, to send between processes (the same machine type on every one: memcpy).
class Bytes {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void Put(const std::vector<double>& v) {
    Put<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  void PutText(const std::string& t) {
    Put<std::uint64_t>(t.size());
    out_ += t;
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& s) : s_(&s) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    Take(&v, sizeof v);
    return v;
  }
  std::string GetText() {
    const std::uint64_t n = Get<std::uint64_t>();
    if (n > s_->size() - pos_) throw std::runtime_error("estimate: a process sent a truncated result");
    std::string t = s_->substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return t;
  }
  std::vector<double> GetVector() {
    const std::uint64_t n = Get<std::uint64_t>();
    if (n > (s_->size() - pos_) / sizeof(double)) throw std::runtime_error("estimate: a process sent a truncated result");
    std::vector<double> v(static_cast<std::size_t>(n));
    Take(v.data(), v.size() * sizeof(double));
    return v;
  }

 private:
  void Take(void* to, std::size_t n) {
    if (n > s_->size() - pos_) throw std::runtime_error("estimate: a process sent a truncated result");
    if (n > 0) std::memcpy(to, s_->data() + pos_, n);
    pos_ += n;
  }
  const std::string* s_;
  std::size_t pos_ = 0;
};

// Runs batches of indexed work (episodes, splitting runs) on this process's threads and, with
// Processes, spreads each batch over the processes and gives every one all the results. The
// results of a batch, and so the estimate, do not depend on threads or processes.
class Runner {
 public:
  Runner(tbb::task_arena& arena, const EstimateHooks& hooks, std::int64_t budget)
      : arena_(arena), hooks_(hooks), budget_(budget) {
    concurrency_ = arena.max_concurrency();
    if (Spread()) {
      // Every process must make the same batches: they agree on the sum of their threads.
      concurrency_ = 0;
      for (const std::string& n : hooks_.processes->all_gather(std::to_string(arena.max_concurrency())))
        concurrency_ += std::stoi(n);
    }
  }
  int Concurrency() const { return concurrency_; }
  bool stopped() const { return stopped_; }
  const EstimateHooks& hooks() const { return hooks_; }

  // out[j] = run(first + j) for j < n, each process running the j with j mod size = its rank.
  // False (and nothing in `out`) when the batch was cancelled on any process: the estimate
  // stops there. An error on any process is thrown on every one, after the exchange (so that
  // none waits for the others for ever).
  template <typename T, typename Run, typename Encode, typename Decode>
  bool Map(std::int64_t first, std::int64_t n, Run run, Encode encode, Decode decode, std::vector<T>& out) {
    const int rank = Spread() ? hooks_.processes->rank : 0, size = Spread() ? hooks_.processes->size : 1;
    std::vector<std::int64_t> mine;
    for (std::int64_t j = rank; j < n; j += size) mine.push_back(j);
    std::vector<T> got(mine.size());
    std::string error;
    try {
      if (!stopped_ && !Cancelled(hooks_))
        arena_.execute([&] {
          tbb::parallel_for(std::size_t{0}, mine.size(), [&](std::size_t k) {
            if (!Cancelled(hooks_)) got[k] = run(first + mine[k]);
          });
        });
    } catch (const std::exception& e) {
      if (!Spread()) throw;
      error = e.what();
    }
    const bool complete = !stopped_ && !Cancelled(hooks_);
    out.clear();
    if (!Spread()) {
      if (complete) out = std::move(got);
      else stopped_ = true;
      return complete;
    }
    // Each process's status first: 0 cancelled, 1 done (its results follow), 2 failed (the
    // error follows).
    Bytes b;
    b.Put<std::uint8_t>(!error.empty() ? 2 : complete ? 1 : 0);
    if (!error.empty()) b.PutText(error);
    else if (complete)
      for (const T& g : got) encode(b, g);
    const std::vector<std::string> all = hooks_.processes->all_gather(b.str());
    std::vector<Reader> readers;
    for (std::size_t r = 0; r < all.size(); ++r) {
      readers.emplace_back(all[r]);
      const std::uint8_t status = readers.back().Get<std::uint8_t>();
      if (status == 2) throw std::runtime_error("process " + std::to_string(r) + ": " + readers.back().GetText());
      if (status == 0) stopped_ = true;
    }
    if (stopped_) return false;
    out.resize(static_cast<std::size_t>(n));
    for (std::int64_t j = 0; j < n; ++j) out[static_cast<std::size_t>(j)] = decode(readers[static_cast<std::size_t>(j % size)]);
    return true;
  }

  // Rank 0's `value` on every process (encode it, decode it back): what a process computed from
  // the shared results, when the processes' arithmetic may differ in the last bits (other
  // machines, another libm) and what follows must not.
  template <typename T, typename Encode, typename Decode>
  T RankZeros(const T& value, Encode encode, Decode decode) {
    if (!Spread()) return value;
    Bytes b;
    if (hooks_.processes->rank == 0) encode(b, value);
    const std::vector<std::string> all = hooks_.processes->all_gather(b.str());
    Reader r(all.front());
    return decode(r);
  }

  void Report(const std::string& stage, std::int64_t sim_steps, std::int64_t episodes, std::int64_t failures) const {
    if (hooks_.progress) hooks_.progress({stage, sim_steps, budget_, episodes, failures});
  }

 private:
  bool Spread() const { return hooks_.processes && hooks_.processes->size > 1; }
  tbb::task_arena& arena_;
  const EstimateHooks& hooks_;
  std::int64_t budget_;
  int concurrency_ = 1;
  bool stopped_ = false;
};

// A Gaussian mixture proposal shared by every step: component j draws dimension i of each step
// from N(mean[j][i], stddev[j][i]^2); a component without a proposal is the nominal.
struct Mixture {
  std::vector<double> weight;
  std::vector<std::optional<ast::Proposal>> component;
};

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

struct Episode {
  bool failed = false;
  int kind = 0;
  std::int64_t steps = 0;
  double log_w = 0.0;   // log p - log q(mixture)
  double score = 0.0;   // -distance at the end (0 at a failure)
  std::vector<double> sum, sum_sq;  // per dimension, over the steps
};

void EncodeEpisode(Bytes& b, const Episode& e) {
  b.Put<std::uint8_t>(e.failed);
  b.Put(e.kind);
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
  e.steps = r.Get<std::int64_t>();
  e.log_w = r.Get<double>();
  e.score = r.Get<double>();
  e.sum = r.GetVector();
  e.sum_sq = r.GetVector();
  return e;
}

double LogSumExp(const std::vector<double>& v) {
  double m = -kInf;
  for (double x : v) m = std::max(m, x);
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (double x : v) s += std::exp(x - m);
  return m + std::log(s);
}

// An episode from the root state; given up (its result meaningless) when cancelled.
Episode RunEpisode(Workers::Worker& w, std::uint64_t seed, const Mixture* mixture, int max_steps,
                   const std::vector<ast::Disturbance>& nominal, const EstimateHooks& hooks) {
  ast::Simulation& sim = *w.sim;
  sim.Restore(*w.root);
  sim::Rng rng(seed);
  Episode e;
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
    log_p += r.log_likelihood;
    if (mixture) {
      const std::span<const double> x = sim.LastDisturbance();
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
          l = r.log_likelihood;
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

// Runs episodes first, first + 1, ... in parallel batches, in index order, until the budget of
// steps is reached (the episode that reaches it is the last one counted): the same episodes
// whatever the thread or process count. `spent` (steps of earlier stages) is for progress.
template <typename Run>
std::vector<Episode> RunToBudget(Runner& runner, const char* stage, Run run, std::int64_t budget, std::int64_t max_episodes,
                                 std::int64_t first = 0, std::int64_t spent = 0) {
  std::vector<Episode> out;
  std::int64_t steps = 0, failures = 0;
  const std::int64_t batch = std::max<std::int64_t>(16, 4 * runner.Concurrency());
  for (std::int64_t i = first; steps < budget && static_cast<std::int64_t>(out.size()) < max_episodes; i += batch) {
    const std::int64_t n = std::min(batch, max_episodes - static_cast<std::int64_t>(out.size()));
    std::vector<Episode> eps;
    if (!runner.Map(i, n, run, EncodeEpisode, DecodeEpisode, eps)) break;
    for (auto& e : eps) {
      if (steps >= budget || static_cast<std::int64_t>(out.size()) >= max_episodes) break;
      steps += e.steps;
      failures += e.failed;
      out.push_back(std::move(e));
    }
    runner.Report(stage, spent + steps, static_cast<std::int64_t>(out.size()), failures);
  }
  return out;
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

// No episode (or run) to estimate from (interrupted before the first batch, or no budget
// left after a fit): p = 0 with the interval [0, 1], every kind too.
Estimate NoEstimate(Estimate e, const std::vector<std::string>& kinds, const Runner& runner) {
  e.p = e.ci_low = 0.0;
  e.std_error = e.ci_high = 1.0;
  for (const auto& k : kinds) e.by_kind[k] = {0.0, 0.0, 1.0, 0};
  Finish(e, runner);
  return e;
}

Estimate MonteCarlo(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<ast::Disturbance>& nominal,
                    const std::vector<std::string>& kinds) {
  const std::uint64_t base = sim::SplitSeed(c.seed, "mc");
  const auto eps = RunToBudget(
      runner, "episodes",
      [&](std::int64_t i) {
        return RunEpisode(workers.Local(), base ^ sim::Mix64(static_cast<std::uint64_t>(i)), nullptr, c.max_steps, nominal, runner.hooks());
      },
      c.budget_steps, std::numeric_limits<std::int64_t>::max());
  Estimate e;
  e.method = "mc";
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
  if (e.failures == 0)
    e.warnings.push_back("no failure seen: the interval's upper end is the one-sided " + std::to_string(c.level) + " bound");
  Finish(e, runner);
  return e;
}

// k-means of the elite episodes' per-step mean disturbances into at most k groups,
// seeded by farthest points from the best episode (deterministic).
std::vector<int> Cluster(const std::vector<const Episode*>& elite, int k) {
  const std::size_t n = elite.size();
  std::vector<int> label(n, 0);
  if (n == 0 || k <= 1) return label;
  const std::size_t dims = elite[0]->sum.size();
  auto feature = [&](std::size_t e, std::size_t i) { return elite[e]->sum[i] / static_cast<double>(elite[e]->steps); };
  std::vector<std::vector<double>> centers;
  centers.push_back(std::vector<double>(dims));
  for (std::size_t i = 0; i < dims; ++i) centers[0][i] = feature(0, i);
  auto dist2 = [&](std::size_t e, const std::vector<double>& c) {
    double d = 0.0;
    for (std::size_t i = 0; i < dims; ++i) d += (feature(e, i) - c[i]) * (feature(e, i) - c[i]);
    return d;
  };
  while (static_cast<int>(centers.size()) < k) {
    std::size_t far = 0;
    double best = -1.0;
    for (std::size_t e = 0; e < n; ++e) {
      double d = kInf;
      for (const auto& c : centers) d = std::min(d, dist2(e, c));
      if (d > best) {
        best = d;
        far = e;
      }
    }
    if (best <= 0.0) break;
    std::vector<double> c(dims);
    for (std::size_t i = 0; i < dims; ++i) c[i] = feature(far, i);
    centers.push_back(std::move(c));
  }
  for (int iter = 0; iter < 50; ++iter) {
    bool changed = false;
    for (std::size_t e = 0; e < n; ++e) {
      int best = 0;
      double bd = kInf;
      for (std::size_t j = 0; j < centers.size(); ++j)
        if (const double d = dist2(e, centers[j]); d < bd) {
          bd = d;
          best = static_cast<int>(j);
        }
      if (label[e] != best) changed = true;
      label[e] = best;
    }
    for (std::size_t j = 0; j < centers.size(); ++j) {
      std::vector<double> c(dims, 0.0);
      int count = 0;
      for (std::size_t e = 0; e < n; ++e)
        if (label[e] == static_cast<int>(j)) {
          ++count;
          for (std::size_t i = 0; i < dims; ++i) c[i] += feature(e, i);
        }
      if (count > 0) {
        for (double& v : c) v /= count;
        centers[j] = std::move(c);
      }
    }
    if (!changed && iter > 0) break;
  }
  return label;
}

// The cross-entropy fit: each component of the new proposal is the likelihood-ratio weighted
// Gaussian of the values its elite episodes drew.
Mixture Fit(const std::vector<const Episode*>& elite, const std::vector<int>& label, int groups,
            const std::vector<ast::Disturbance>& nominal, double min_stddev) {
  Mixture m;
  const std::size_t dims = nominal.size();
  double max_log_w = -kInf;
  for (const Episode* e : elite) max_log_w = std::max(max_log_w, e->log_w);
  for (int j = 0; j < groups; ++j) {
    double w_sum = 0.0, n_sum = 0.0;
    std::vector<double> s(dims, 0.0), s2(dims, 0.0);
    for (std::size_t e = 0; e < elite.size(); ++e) {
      if (label[e] != j) continue;
      const double w = std::exp(elite[e]->log_w - max_log_w);
      w_sum += w;
      n_sum += w * static_cast<double>(elite[e]->steps);
      for (std::size_t i = 0; i < dims; ++i) {
        s[i] += w * elite[e]->sum[i];
        s2[i] += w * elite[e]->sum_sq[i];
      }
    }
    if (!(w_sum > 0.0) || !(n_sum > 0.0)) continue;
    ast::Proposal q;
    for (std::size_t i = 0; i < dims; ++i) {
      const double mean = s[i] / n_sum;
      const double var = std::max(0.0, s2[i] / n_sum - mean * mean);
      q.mean.push_back(mean);
      q.stddev.push_back(std::max(min_stddev * nominal[i].stddev, std::sqrt(var)));
    }
    m.component.emplace_back(std::move(q));
  }
  // Equal shares: a component whose elite are fewer (one side of a symmetric failure, say) is
  // not starved in the next generation and lost; the likelihood ratio corrects the shares.
  m.weight.assign(m.component.size(), 1.0 / static_cast<double>(std::max<std::size_t>(1, m.component.size())));
  return m;
}

Estimate ImportanceSampling(Workers& workers, Runner& runner, const EstimateConfig& c,
                            const std::vector<ast::Disturbance>& nominal, const std::vector<std::string>& kinds) {
  Estimate e;
  e.method = "is";
  Mixture q{{1.0}, {std::nullopt}};
  const std::int64_t fit_budget = static_cast<std::int64_t>(c.ce_budget_share * static_cast<double>(c.budget_steps));
  std::int64_t used = 0;
  std::int64_t next = 0;  // episode index, so that every episode has its own seed
  const std::uint64_t base = sim::SplitSeed(c.seed, "is");
  auto run = [&](const Mixture& m) {
    return [&, m](std::int64_t i) {
      return RunEpisode(workers.Local(), base ^ sim::Mix64(static_cast<std::uint64_t>(i)), &m, c.max_steps, nominal, runner.hooks());
    };
  };
  bool reached = false;
  for (int it = 0; it < c.ce_iterations && !reached && used < fit_budget && !runner.stopped(); ++it) {
    const auto eps = RunToBudget(runner, "fit", run(q), fit_budget - used, c.ce_population, next, used);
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
    const std::vector<int> label = Cluster(elite, c.mixture);
    // Every process fits the same elite; rank 0's fit is the one all of them use.
    const Mixture fitted = runner.RankZeros(Fit(elite, label, c.mixture, nominal, c.min_stddev), EncodeMixture, DecodeMixture);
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
    eps = RunToBudget(runner, "episodes", run(final_q), c.budget_steps - used, std::numeric_limits<std::int64_t>::max(), next, used);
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
  e.ci_high = e.p + z * e.std_error;
  e.ess = sum2 > 0.0 ? sum * sum / sum2 : 0.0;
  e.max_weight_share = sum > 0.0 ? wmax / sum : 0.0;
  e.weight_cv = e.p > 0.0 ? std::sqrt(var) / e.p : kInf;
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
    e.by_kind[kinds[k]] = {pk, std::max(0.0, pk - z * se), pk + z * se, f};
  }
  if (e.failures == 0) e.warnings.push_back("no failure under the proposal: the estimate 0 says little");
  else if (e.ess < 30.0 || e.max_weight_share > 0.3)
    e.warnings.push_back("degenerate weights: effective sample size " + std::to_string(e.ess) + ", the largest weight " +
                         std::to_string(e.max_weight_share) + " of the total; the interval is not to be trusted");
  Finish(e, runner);
  return e;
}

// ---------------------------------------------------------------------------------------------
// Adaptive multilevel splitting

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

}  // namespace

Estimate EstimateFailureProbability(const SimulationFactory& factory, const EstimateConfig& config, const EstimateHooks& hooks) {
  config.Validate();
  std::unique_ptr<ast::Simulation> probe = factory();
  const std::vector<ast::Disturbance> nominal = probe->Disturbances();
  const std::vector<std::string> kinds = probe->EventKinds();
  if (config.method == "is" && !probe->AcceptsProposal())
    throw sim::InputError("estimate", "method", "is", "the system does not sample under proposals");
  probe.reset();
  tbb::task_arena arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic);
  Workers workers(factory, config.reset_seed);
  Runner runner(arena, hooks, config.budget_steps);
  if (config.method == "mc") return MonteCarlo(workers, runner, config, nominal, kinds);
  if (config.method == "is") return ImportanceSampling(workers, runner, config, nominal, kinds);
  return Splitting(workers, runner, config, kinds);
}

nlohmann::json ToJson(const Estimate& e) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json kinds = nlohmann::json::object();
  for (const auto& [k, v] : e.by_kind)
    kinds[k] = {{"p", num(v.p)}, {"ci_low", num(v.ci_low)}, {"ci_high", num(v.ci_high)}, {"failures", v.failures}};
  nlohmann::json j = {{"method", e.method},        {"p", num(e.p)},           {"std_error", num(e.std_error)},
                      {"ci_low", num(e.ci_low)},   {"ci_high", num(e.ci_high)}, {"rel_error", num(e.rel_error)},
                      {"sim_steps", e.sim_steps},  {"episodes", e.episodes},  {"failures", e.failures},
                      {"by_kind", kinds},          {"interrupted", e.interrupted}, {"warnings", e.warnings}};
  if (e.method == "is")
    j["importance"] = {{"ess", num(e.ess)}, {"max_weight_share", num(e.max_weight_share)}, {"weight_cv", num(e.weight_cv)},
                       {"ce_fits", e.ce_fits}, {"fit_steps", e.fit_steps}};
  if (e.method == "ams") j["splitting"] = {{"runs", e.episodes}, {"mean_levels", num(e.levels)}};
  return j;
}

}  // namespace mldm::search
