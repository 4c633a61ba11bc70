// The failure-probability estimators (ast/estimate.h): interval formulas against known
// values, importance weights on a Gaussian tail, splitting and the others on walk1d against
// the exact answer within tolerances from their own variance estimates, and determinism.
#include "ast/estimate.h"

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "ast/disturbance.h"
#include "ast/exact_systems.h"
#include "ast/walk1d.h"
#include "sim/input.h"
#include "sim/rng.h"
#include "sim/stats.h"

namespace mldm::ast {
namespace {

// One step: x ~ N(0, 1), a failure when x > 3. P = 1 - Phi(3) = 1.349898e-3.
class GaussianTail final : public ast::Simulation {
 public:
  std::vector<ast::Disturbance> Disturbances() const override { return {{"x", 0.0, 1.0}}; }
  std::vector<std::string> EventKinds() const override { return {"tail"}; }
  void Reset(std::uint64_t) override { x_ = 0.0, stepped_ = false; }
  ast::StepResult Step(std::uint64_t seed) override { return Advance(seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t seed, const ast::Proposal& q) override { return Advance(seed, &q); }
  std::span<const double> LastDisturbance() const override { return values_; }
  double Distance() const override { return stepped_ ? std::max(0.0, 3.0 - x_) : 3.0; }
  std::shared_ptr<const ast::SimState> Save() const override { return std::make_shared<State>(State{{}, x_, stepped_}); }
  void Restore(const ast::SimState& s) override {
    const auto& st = dynamic_cast<const State&>(s);
    x_ = st.x;
    stepped_ = st.stepped;
  }

 private:
  struct State : ast::SimState {
    State(ast::SimState, double x_in, bool s) : x(x_in), stepped(s) {}
    double x;
    bool stepped;
  };
  ast::StepResult Advance(std::uint64_t seed, const ast::Proposal* q) {
    const auto d = Disturbances();
    const ast::DisturbanceSample s = ast::SampleDisturbance(seed, d, q, values_);
    x_ = values_[0];
    stepped_ = true;
    ast::StepResult r;
    r.log_likelihood = s.log_likelihood;
    r.proposal_log_likelihood = s.proposal_log_likelihood;
    r.event = x_ > 3.0;
    r.done = true;
    r.distance = Distance();
    return r;
  }
  double x_ = 0.0;
  bool stepped_ = false;
  std::vector<double> values_;
};

// GaussianTail, but reporting no values from its steps: importance sampling cannot weigh them.
class MisreportingTail final : public ast::Simulation {
 public:
  std::vector<ast::Disturbance> Disturbances() const override { return inner_.Disturbances(); }
  std::vector<std::string> EventKinds() const override { return inner_.EventKinds(); }
  void Reset(std::uint64_t seed) override { inner_.Reset(seed); }
  ast::StepResult Step(std::uint64_t seed) override { return inner_.Step(seed); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t seed, const ast::Proposal& q) override { return inner_.StepUnder(seed, q); }
  std::span<const double> LastDisturbance() const override { return {}; }
  double Distance() const override { return inner_.Distance(); }
  std::shared_ptr<const ast::SimState> Save() const override { return inner_.Save(); }
  void Restore(const ast::SimState& s) override { inner_.Restore(s); }

 private:
  GaussianTail inner_;
};

// One step that fails with a probability set by the reset seed: 0.3 for half of the seeds,
// 0.02 for the others. Marginally over the seed, P = 0.16.
class CoinOfTheSeed final : public ast::OneDimensionSystem {
 public:
  static double Q(std::uint64_t seed) { return (sim::Mix64(seed) & 1u) ? 0.3 : 0.02; }
  void Reset(std::uint64_t seed) override {
    OneDimensionSystem::Reset(seed);
    cut_ = sim::NormalQuantile(1.0 - Q(seed));
  }

 private:
  double Move(double, double z) const override { return z > cut_ ? 1.0 : 0.0; }
  bool Fails(double x) const override { return x > 0.5; }
  double DistanceAt(double) const override { return 1.0; }
  int Horizon() const override { return 1; }
  double cut_ = 0.0;
};

// Never fails: its distance stays 1 for 5 steps.
class Harmless final : public ast::OneDimensionSystem {
 private:
  double Move(double x, double) const override { return x; }
  bool Fails(double) const override { return false; }
  double DistanceAt(double) const override { return 1.0; }
  int Horizon() const override { return 5; }
};

// Breaks the contract: its distance is 0 after the first step, without a failure.
class ZeroWithoutFailure final : public ast::OneDimensionSystem {
 private:
  double Move(double x, double) const override { return x + 1.0; }
  bool Fails(double) const override { return false; }
  double DistanceAt(double x) const override { return x > 0.5 ? 0.0 : 1.0; }
  int Horizon() const override { return 3; }
};

SimulationFactory Walk(double threshold) {
  ast::Walk1dParams p;
  p.threshold = threshold;
  return [p] { return std::make_unique<ast::Walk1d>(p); };
}

EstimateConfig Config(const std::string& method, std::int64_t budget, int threads = 2) {
  EstimateConfig c;
  c.method = method;
  c.budget.sim_steps = budget;
  c.threads = threads;
  return c;
}

TEST(Estimate, ClopperPearsonMatchesKnownIntervals) {
  // Values from the beta quantiles (e.g. R's binom.test).
  BinomialInterval a = ClopperPearson(5, 10);
  EXPECT_NEAR(a.lo, 0.187086, 1e-6);
  EXPECT_NEAR(a.hi, 0.812914, 1e-6);
  a = ClopperPearson(1, 100);
  EXPECT_NEAR(a.lo, 0.000253146, 1e-8);
  EXPECT_NEAR(a.hi, 0.0544594, 1e-6);
  a = ClopperPearson(10, 10);
  EXPECT_NEAR(a.lo, 0.691503, 1e-6);
  EXPECT_EQ(a.hi, 1.0);
  // No failure: the two-sided interval's upper end is 1 - 0.025^(1/n) (R: binom.test(0, 1000)
  // gives [0, 0.003682084]), not the one-sided 1 - 0.05^(1/n) = 0.002991.
  a = ClopperPearson(0, 1000);
  EXPECT_EQ(a.lo, 0.0);
  EXPECT_NEAR(a.hi, 0.003682084, 1e-9);
  EXPECT_NEAR(a.hi, 1.0 - std::pow(0.025, 1e-3), 1e-15);
  // Every trial failed: the mirror image.
  a = ClopperPearson(1000, 1000);
  EXPECT_NEAR(a.lo, 1.0 - 0.003682084, 1e-9);
  EXPECT_EQ(a.hi, 1.0);
  // The closed forms agree with the general beta quantiles next to them.
  const BinomialInterval one = ClopperPearson(1, 1000);
  EXPECT_GT(one.hi, ClopperPearson(0, 1000).hi);
  EXPECT_LT(ClopperPearson(999, 1000).lo, ClopperPearson(1000, 1000).lo);
}

TEST(Estimate, TheExactWalkProbabilitiesAreThePublishedOnes) {
  EXPECT_NEAR(ast::Walk1dExactFailureProbability(0, 10, 30, 1, 50), 0.10874, 2e-5);
  EXPECT_NEAR(ast::Walk1dExactFailureProbability(0, 20, 30, 1, 50) / 3.659e-4, 1.0, 3e-4);
  // A single step is the normal tail, twice.
  EXPECT_NEAR(ast::Walk1dExactFailureProbability(0, 2, 1, 1, 50), 2 * (1 - sim::NormalCdf(2)), 1e-5);  // midpoint rule
}

TEST(Estimate, ImportanceSamplingWeighsAGaussianTailExactly) {
  const double exact = 1.0 - sim::NormalCdf(3.0);
  EstimateConfig c = Config("is", 20000);
  const Estimate e = EstimateFailureProbability([] { return std::make_unique<GaussianTail>(); }, c);
  EXPECT_GT(e.ce_fits, 0);
  EXPECT_GT(e.ess, 1000.0);
  EXPECT_LT(e.max_weight_share, 0.01);
  EXPECT_TRUE(e.warnings.empty());
  EXPECT_NEAR(e.p, exact, 4.0 * e.std_error);
  EXPECT_LT(e.rel_error, 0.05);
  EXPECT_LE(e.ci_low, exact);
  EXPECT_GE(e.ci_high, exact);
  // Plain Monte Carlo with the same budget sees a few failures at best.
  const Estimate m = EstimateFailureProbability([] { return std::make_unique<GaussianTail>(); }, Config("mc", 20000));
  EXPECT_GT(m.rel_error, 4 * e.rel_error);
}

TEST(Estimate, ImportanceSamplingRefusesASystemThatMisreportsItsValues) {
  try {
    EstimateFailureProbability([] { return std::make_unique<MisreportingTail>(); }, Config("is", 20000));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("LastDisturbance() gave 0 values for the 1 disturbances"), std::string::npos) << e.what();
  }
}

TEST(Estimate, MonteCarloOnTheWalkCoversTheExactValue) {
  const Estimate e = EstimateFailureProbability(Walk(10), Config("mc", 150000));
  // The estimate is the failing share of the episodes counted, its interval their exact
  // binomial one, and the walk's only failure kind holds every failure.
  ASSERT_GT(e.episodes, 0);
  EXPECT_DOUBLE_EQ(e.p, static_cast<double>(e.failures) / static_cast<double>(e.episodes));
  const BinomialInterval exact_ci = ClopperPearson(e.failures, e.episodes);
  EXPECT_DOUBLE_EQ(e.ci_low, exact_ci.lo);
  EXPECT_DOUBLE_EQ(e.ci_high, exact_ci.hi);
  EXPECT_EQ(e.by_kind.at("crossing").failures, e.failures);
  EXPECT_GE(e.sim_steps, 150000);
  EXPECT_LE(e.ci_low, 0.10874);
  EXPECT_GE(e.ci_high, 0.10874);
  EXPECT_NEAR(e.p, 0.10874, 4 * e.std_error);
  EXPECT_LT(e.rel_error, 0.06);  // 5000 episodes: sqrt((1 - p) / (p n)) = 0.04; an inflated error would not pass
}

TEST(Estimate, SplittingOnTheWalkIsWithinItsOwnVariance) {
  const double exact = ast::Walk1dExactFailureProbability(0, 15, 30, 1, 50);
  const Estimate e = EstimateFailureProbability(Walk(15), Config("ams", 300000));
  EXPECT_GT(e.episodes, 10);
  EXPECT_LT(e.rel_error, 0.1);
  EXPECT_NEAR(e.p, exact, 3.5 * e.std_error);
  const auto& k = e.by_kind.at("crossing");
  EXPECT_DOUBLE_EQ(k.p, e.p);
}

TEST(Estimate, MarginalOverTheResetSeedIsTheMeanOfItsConditionals) {
  const SimulationFactory coin = [] { return std::make_unique<CoinOfTheSeed>(); };
  // By default every episode draws its own reset seed: p integrates over the system's noise.
  const Estimate marginal = EstimateFailureProbability(coin, Config("mc", 20000));
  EXPECT_EQ(marginal.episodes, 20000);
  EXPECT_NEAR(marginal.p, 0.16, 4.0 * std::sqrt(0.16 * 0.84 / 20000));
  EXPECT_NE(marginal.probability_of.find("a reset seed drawn per episode"), std::string::npos) << marginal.probability_of;
  // Given a reset seed, p is the failure probability of that seed's system.
  for (std::uint64_t seed : {1ull, 2ull, 3ull, 4ull}) {
    EstimateConfig c = Config("mc", 20000);
    c.reset_seed = seed;
    const Estimate e = EstimateFailureProbability(coin, c);
    const double q = CoinOfTheSeed::Q(seed);
    EXPECT_NEAR(e.p, q, 4.0 * std::sqrt(q * (1 - q) / 20000)) << seed;
    EXPECT_LE(e.ci_low, q);
    EXPECT_GE(e.ci_high, q);
    EXPECT_NE(e.probability_of.find("given the system's reset seed " + std::to_string(seed)), std::string::npos);
  }
  // Splitting's particles draw theirs at their start too.
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 20;
  const Estimate ams = EstimateFailureProbability(coin, c);
  EXPECT_NEAR(ams.p, 0.16, 4.0 * ams.std_error);
  EXPECT_LE(ams.ci_low, 0.16);
  EXPECT_GE(ams.ci_high, 0.16);
}

TEST(Estimate, OverSeveralLayoutsEachEpisodeDrawsOne) {
  const double p10 = ast::Walk1dExactFailureProbability(0, 10, 30, 1, 50);
  const double p12 = ast::Walk1dExactFailureProbability(0, 12, 30, 1, 50);
  const SimulationFactories layouts{Walk(10), Walk(12)};
  const Estimate mc = EstimateFailureProbability(layouts, Config("mc", 300000));
  ASSERT_EQ(mc.starts_by_system.size(), 2u);
  const double n = static_cast<double>(mc.episodes);
  // Uniform draws: each layout gets about half of the episodes (binomial, 4 sd).
  EXPECT_NEAR(static_cast<double>(mc.starts_by_system[0]) / n, 0.5, 4.0 * std::sqrt(0.25 / n));
  EXPECT_EQ(mc.starts_by_system[0] + mc.starts_by_system[1], mc.episodes);
  EXPECT_NEAR(mc.p, (p10 + p12) / 2, 4.0 * mc.std_error);
  for (int l = 0; l < 2; ++l) {
    const double exact = l == 0 ? p10 : p12;
    const double nl = static_cast<double>(mc.starts_by_system[static_cast<std::size_t>(l)]);
    EXPECT_NEAR(mc.p_by_system[static_cast<std::size_t>(l)], exact, 4.0 * std::sqrt(exact * (1 - exact) / nl)) << l;
  }
  EXPECT_NE(mc.probability_of.find("over 2 systems"), std::string::npos);
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 30;
  const Estimate ams = EstimateFailureProbability(layouts, c);
  EXPECT_NEAR(ams.p, (p10 + p12) / 2, 4.0 * ams.std_error);
  // The layouts' shares of the estimate add up to it, and each is near its exact value.
  EXPECT_NEAR((ams.p_by_system[0] + ams.p_by_system[1]) / 2, ams.p, 1e-12);
  EXPECT_NEAR(ams.p_by_system[0] / p10, 1.0, 0.3);
  EXPECT_NEAR(ams.p_by_system[1] / p12, 1.0, 0.5);
}

TEST(Estimate, SplittingOnTiedScoresMatchesTheExactBinomialTail) {
  // 10 climbs in 30 steps at q = 0.1: P = 4.5436e-4. Every level is an integer, and a whole
  // group of particles dies at once.
  const double cut = sim::NormalQuantile(0.9);
  EXPECT_NEAR(ast::Ladder::ClimbProbability(cut), 0.1, 1e-12);
  const double exact = ast::Ladder::Exact(10, 30, cut);
  EXPECT_NEAR(exact, 4.5435511e-4, 1e-10);  // the binomial tail, summed in Python
  const SimulationFactory ladder = [cut] { return std::make_unique<ast::Ladder>(10, 30, cut); };
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 40;
  const Estimate e = EstimateFailureProbability(ladder, c);
  EXPECT_EQ(e.runs, 40);
  EXPECT_EQ(e.pilot_runs, 0);
  // Episodes are the particles' episodes: every run starts 100, and branches more at each level.
  EXPECT_EQ(e.episodes, e.starts_by_system[0]);
  EXPECT_GE(e.episodes, 40 * c.ams_particles + std::llround(e.levels * 40));
  std::int64_t kind_failures = 0;
  for (const auto& [kind, k] : e.by_kind) kind_failures += k.failures;
  EXPECT_EQ(kind_failures, e.failures);
  EXPECT_NEAR(e.p, exact, 3.5 * e.std_error);
  EXPECT_LE(e.ci_low, exact);
  EXPECT_GE(e.ci_high, exact);
  EXPECT_LT(e.rel_error, 0.25);
  // Monte Carlo on the same steps would see about 0.45 failures per thousand episodes.
  const Estimate mc = EstimateFailureProbability(ladder, Config("mc", e.sim_steps));
  EXPECT_GT(mc.rel_error, 2.0 * e.rel_error);
}

TEST(Estimate, SplittingScoresARisingDistanceByItsBestSoFar) {
  // The walk turns back often; scored by its last distance, a particle that came within 1 of
  // the threshold and turned back would rank below one that never came near. By its best it
  // does not, and the estimate is walk1d's exact one.
  const double exact = ast::Walk1dExactFailureProbability(0, 14, 30, 1, 50);
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 30;
  const Estimate e = EstimateFailureProbability([] { return std::make_unique<ast::ReturningWalk>(14.0, 30); }, c);
  EXPECT_NEAR(e.p, exact, 3.5 * e.std_error);
  EXPECT_LE(e.ci_low, exact);
  EXPECT_GE(e.ci_high, exact);
  EXPECT_LT(e.rel_error, 0.15);
  // The same walk with its distance kept as a closest approach (walk1d's own) agrees with it.
  const Estimate w = EstimateFailureProbability(Walk(14), c);
  EXPECT_NEAR(w.p, exact, 3.5 * w.std_error);
}

TEST(Estimate, SplittingRunsAreFixedBeforeTheyRun) {
  EstimateConfig c = Config("ams", 1);  // the budget does not count once the runs are given
  c.ams_runs = 7;
  const Estimate fixed = EstimateFailureProbability(Walk(12), c);
  EXPECT_EQ(fixed.runs, 7);
  EXPECT_EQ(fixed.pilot_runs, 0);
  bool warned = false;
  for (const auto& w : fixed.warnings) warned |= w.find("only 7 splitting runs") != std::string::npos;
  EXPECT_TRUE(warned);
  // From a pilot: 4 runs of a tenth of the particles, not in the estimate, then as many runs
  // as the rest of the budget pays for at the pilot's cost per particle.
  c = Config("ams", 200000);
  const Estimate piloted = EstimateFailureProbability(Walk(12), c);
  EXPECT_EQ(piloted.pilot_runs, 4);
  EXPECT_GT(piloted.pilot_steps, 0);
  const double per_run = static_cast<double>(piloted.pilot_steps) / 4 * 10;
  EXPECT_EQ(piloted.runs, std::llround(static_cast<double>(200000 - piloted.pilot_steps) / per_run));
  EXPECT_NEAR(static_cast<double>(piloted.sim_steps), 200000.0, 0.25 * 200000);
}

TEST(Estimate, SplittingRefusesADistanceOfZeroWithoutAFailure) {
  // Taken as a failure, it would end the run with every particle "failed" and an estimate of 0.
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 2;
  try {
    EstimateFailureProbability([] { return std::make_unique<ZeroWithoutFailure>(); }, c);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("distance of 0.000000 without a failure"), std::string::npos) << e.what();
  }
}

TEST(Estimate, WithNoFailureTheIntervalIsAnHonestBound) {
  const SimulationFactory harmless = [] { return std::make_unique<Harmless>(); };
  // Splitting: every particle ties at the start and the run dies out; the interval's upper end
  // is the exact bound from the runs' initial particles, nominal episodes none of which failed.
  EstimateConfig c = Config("ams", 1);
  c.ams_runs = 5;
  const Estimate ams = EstimateFailureProbability(harmless, c);
  EXPECT_EQ(ams.p, 0.0);
  EXPECT_EQ(ams.extinct_runs, 5);
  EXPECT_DOUBLE_EQ(ams.ci_high, ClopperPearson(0, 5 * 100).hi);
  // Importance sampling: the failures under the proposal are bounded by the binomial bound and
  // a weight by 1 / (the nominal's share): not the interval [0, 0] of a zero variance.
  const Estimate is = EstimateFailureProbability(harmless, Config("is", 20000));
  EXPECT_EQ(is.p, 0.0);
  EXPECT_GT(is.ci_high, 0.0);
  EXPECT_LE(is.ci_high, 1.0);
  EXPECT_NEAR(is.ci_high, std::min(1.0, 10.0 * ClopperPearson(0, is.episodes).hi), 1e-12);
  EXPECT_EQ(is.by_kind.at("failure").ci_high, is.ci_high);  // each kind with none seen too
  // Monte Carlo: the exact two-sided bound.
  const Estimate mc = EstimateFailureProbability(harmless, Config("mc", 5000));
  EXPECT_DOUBLE_EQ(mc.ci_high, 1.0 - std::pow(0.025, 1.0 / 1000));
}

TEST(Estimate, ImportanceSamplingOnTheRareWalk) {
  const Estimate e = EstimateFailureProbability(Walk(20), Config("is", 100000));
  EXPECT_NEAR(e.p, 3.659e-4, 4 * e.std_error);
  EXPECT_LT(e.rel_error, 0.1);
}

TEST(Estimate, EveryMethodIsTheSameWhateverTheThreadCount) {
  for (const std::string m : {"mc", "is", "ams"}) {
    const Estimate a = EstimateFailureProbability(Walk(12), Config(m, 30000, 1));
    const Estimate b = EstimateFailureProbability(Walk(12), Config(m, 30000, 2));
    const Estimate c = EstimateFailureProbability(Walk(12), Config(m, 30000, 2));
    EXPECT_EQ(a.p, b.p) << m;
    EXPECT_EQ(a.std_error, b.std_error) << m;
    EXPECT_EQ(a.sim_steps, b.sim_steps) << m;
    EXPECT_EQ(b.p, c.p) << m;
    EstimateConfig other = Config(m, 30000, 2);
    other.seed = 2;
    EXPECT_NE(EstimateFailureProbability(Walk(12), other).p, a.p) << m;
  }
}

// Processes emulated by threads: all_gather hands every "process" every one's bytes.
class Exchange {
 public:
  explicit Exchange(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}
  std::vector<std::string> AllGather(int rank, const std::string& mine) {
    std::unique_lock<std::mutex> lock(mu_);
    const std::int64_t round = round_;
    slots_[static_cast<std::size_t>(rank)] = mine;
    if (++arrived_ == size_) {
      result_ = slots_;
      arrived_ = 0;
      ++round_;
      cv_.notify_all();
      return result_;
    }
    cv_.wait(lock, [&] { return round_ != round; });
    return result_;
  }
  std::int64_t rounds() const { return round_; }

 private:
  int size_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::string> slots_, result_;
  int arrived_ = 0;
  std::int64_t round_ = 0;
};

// Runs body(hooks, rank) on `size` processes emulated by threads, sharing one Exchange; returns
// how many exchanges there were.
template <typename Body>
std::int64_t OnProcesses(int size, Body body) {
  Exchange exchange(size);
  std::vector<Processes> procs(static_cast<std::size_t>(size));
  std::vector<std::thread> threads;
  for (int r = 0; r < size; ++r) {
    procs[static_cast<std::size_t>(r)] = {r, size, [&exchange, r](const std::string& s) { return exchange.AllGather(r, s); }};
    threads.emplace_back([&, r] {
      EstimateHooks hooks;
      hooks.processes = &procs[static_cast<std::size_t>(r)];
      body(hooks, r);
    });
  }
  for (auto& t : threads) t.join();
  return exchange.rounds();
}

TEST(Estimate, SpreadOverProcessesItIsWhatOneProcessGives) {
  for (const std::string m : {"mc", "is", "ams"}) {
    const Estimate one = EstimateFailureProbability(Walk(12), Config(m, 40000, 2));
    constexpr int kSize = 3;  // an uneven split of every batch
    std::vector<Estimate> got(kSize);
    const std::int64_t rounds = OnProcesses(kSize, [&](const EstimateHooks& hooks, int r) {
      got[static_cast<std::size_t>(r)] = EstimateFailureProbability(Walk(12), Config(m, 40000, 1), hooks);
    });
    EXPECT_GT(rounds, 3) << m;
    for (const Estimate& e : got) {
      EXPECT_EQ(e.p, one.p) << m;
      EXPECT_EQ(e.std_error, one.std_error) << m;
      EXPECT_EQ(e.sim_steps, one.sim_steps) << m;
      EXPECT_EQ(e.episodes, one.episodes) << m;
      EXPECT_EQ(e.runs, one.runs) << m;
      EXPECT_EQ(e.ess, one.ess) << m;
      EXPECT_EQ(e.levels, one.levels) << m;
      EXPECT_FALSE(e.interrupted);
    }
  }
}

// A simulation that fails on its first step.
class Broken final : public ast::Simulation {
 public:
  std::vector<ast::Disturbance> Disturbances() const override { return {{"x", 0.0, 1.0}}; }
  std::vector<std::string> EventKinds() const override { return {"tail"}; }
  void Reset(std::uint64_t) override {}
  ast::StepResult Step(std::uint64_t) override { throw std::runtime_error("broken simulator"); }
  double Distance() const override { return 1.0; }
  std::shared_ptr<const ast::SimState> Save() const override { return std::make_shared<ast::SimState>(); }
  void Restore(const ast::SimState&) override {}
};

TEST(Estimate, AnErrorOnOneProcessIsAnErrorOnAllOfThem) {
  // Process 1's simulator throws: every process must end with its error rather than wait for
  // the others at the next exchange.
  for (const std::string m : {"mc", "ams"}) {
    constexpr int kSize = 3;
    std::vector<std::string> errors(kSize);
    OnProcesses(kSize, [&](const EstimateHooks& hooks, int r) {
      SimulationFactory factory = [r]() -> std::unique_ptr<ast::Simulation> {
        if (r == 1) return std::make_unique<Broken>();
        return std::make_unique<GaussianTail>();
      };
      try {
        EstimateFailureProbability(factory, Config(m, 10000, 1), hooks);
      } catch (const std::runtime_error& e) {
        errors[static_cast<std::size_t>(r)] = e.what();
      }
    });
    for (const std::string& e : errors) EXPECT_EQ(e, "process 1: broken simulator") << m;
  }
}

TEST(Estimate, AnInterruptedEstimateIsOverTheBatchesDone) {
  for (const std::string m : {"mc", "ams"}) {
    std::atomic<bool> cancel{false};
    std::atomic<std::int64_t> live{0};
    int batches = 0;
    EstimateHooks hooks;
    hooks.cancel = &cancel;
    hooks.live_steps = &live;
    hooks.progress = [&](const EstimateProgress& p) {
      EXPECT_EQ(p.budget_sim_steps, 10000000);
      if (++batches == 3) cancel = true;  // stops the fourth batch
    };
    EstimateConfig config = Config(m, 10000000, 2);
    if (m == "ams") config.ams_runs = 100000;  // no pilot: the runs are the batches
    const Estimate e = EstimateFailureProbability(Walk(12), config, hooks);
    EXPECT_TRUE(e.interrupted) << m;
    EXPECT_EQ(batches, 3) << m;
    EXPECT_GT(e.sim_steps, 0) << m;
    EXPECT_LT(e.sim_steps, 10000000) << m;
    EXPECT_GE(live.load(), e.sim_steps) << m;
    EXPECT_FALSE(e.warnings.empty());
    // The same as an estimate given just the steps (splitting: the runs) the interrupted one used.
    EstimateConfig just = Config(m, e.sim_steps, 2);
    if (m == "ams") just.ams_runs = static_cast<int>(e.runs);
    const Estimate same = EstimateFailureProbability(Walk(12), just);
    EXPECT_FALSE(same.interrupted);
    EXPECT_EQ(same.p, e.p) << m;
    EXPECT_EQ(same.sim_steps, e.sim_steps) << m;
    EXPECT_EQ(same.episodes, e.episodes) << m;
    EXPECT_EQ(same.runs, e.runs) << m;
  }
  // Cancelled before anything was done: no estimate, an interval of [0, 1].
  std::atomic<bool> cancel{true};
  EstimateHooks hooks;
  hooks.cancel = &cancel;
  for (const std::string m : {"mc", "is", "ams"}) {
    const Estimate e = EstimateFailureProbability(Walk(12), Config(m, 100000, 2), hooks);
    EXPECT_TRUE(e.interrupted) << m;
    EXPECT_EQ(e.sim_steps, 0) << m;
    EXPECT_EQ(e.p, 0.0) << m;
    EXPECT_EQ(e.ci_high, 1.0) << m;
  }
}

TEST(Estimate, BadSettingsAreInputErrors) {
  EstimateConfig c;
  c.method = "magic";
  EXPECT_THROW(c.Validate(), sim::InputError);
  c = EstimateConfig{};
  c.budget.sim_steps = 0;
  EXPECT_THROW(c.Validate(), sim::InputError);
  c = EstimateConfig{};
  c.ams_particles = 1;
  EXPECT_THROW(c.Validate(), sim::InputError);
}


// Estimates whose results must agree bit for bit.
void ExpectSame(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(a.p, b.p) << what;
  EXPECT_EQ(a.std_error, b.std_error) << what;
  EXPECT_EQ(a.ci_low, b.ci_low) << what;
  EXPECT_EQ(a.ci_high, b.ci_high) << what;
  EXPECT_EQ(a.sim_steps, b.sim_steps) << what;
  EXPECT_EQ(a.episodes, b.episodes) << what;
  EXPECT_EQ(a.runs, b.runs) << what;
  EXPECT_EQ(a.failures, b.failures) << what;
  EXPECT_EQ(a.ess, b.ess) << what;
  EXPECT_EQ(a.ce_fits, b.ce_fits) << what;
  EXPECT_EQ(a.levels, b.levels) << what;
  EXPECT_EQ(a.pilot_runs, b.pilot_runs) << what;
  EXPECT_EQ(a.p_by_system, b.p_by_system) << what;
  ASSERT_EQ(a.by_kind.size(), b.by_kind.size()) << what;
  for (const auto& [k, v] : a.by_kind) {
    EXPECT_EQ(v.p, b.by_kind.at(k).p) << what << " " << k;
    EXPECT_EQ(v.ci_high, b.by_kind.at(k).ci_high) << what << " " << k;
  }
}

// The first `keep` records of a journal, in stage order (a session killed after them).
EstimateJournal Prefix(const EstimateJournal& j, std::int64_t keep) {
  EstimateJournal out;
  for (const auto& st : j.stages) {
    if (keep <= 0) break;
    EstimateJournal::Stage s{st.first, {}};
    for (const auto& r : st.records) {
      if (keep <= 0) break;
      s.records.push_back(r);
      --keep;
    }
    out.stages.push_back(std::move(s));
  }
  return out;
}

TEST(EstimateJournal, ResumedFromAnyPointAnEstimateIsTheStraightOne) {
  struct Case {
    std::string method;
    SimulationFactories systems;
    int ams_runs;
  };
  SimulationFactories layouts = {Walk(9), Walk(11)};
  for (const Case& k : {Case{"mc", {Walk(12)}, 0}, Case{"is", {Walk(12)}, 0}, Case{"ams", {Walk(12)}, 0},
                        Case{"ams", layouts, 6}, Case{"mc", layouts, 0}}) {
    const std::string what = k.method + " over " + std::to_string(k.systems.size());
    const Estimate straight = EstimateFailureProbability(k.systems, [&] {
      EstimateConfig c = Config(k.method, 30000, 2);
      c.ams_runs = k.ams_runs;
      return c;
    }());
    EstimateConfig c = Config(k.method, 30000, 2);
    c.ams_runs = k.ams_runs;
    EstimateJournal full;
    int calls = 0;
    EstimateHooks hooks;
    hooks.journal = &full;
    hooks.journaled = [&](const EstimateJournal&) { ++calls; };
    ExpectSame(EstimateFailureProbability(k.systems, c, hooks), straight, what + ", journaled");
    const std::int64_t n = full.Records();
    ASSERT_GT(n, 3) << what;
    EXPECT_GT(calls, 0) << what;
    if (k.method == "is") {
      EXPECT_GE(full.stages.size(), 2u) << what;  // fits, then the final stage
    }
    // Resumed from a prefix, with another thread count: the same estimate, and the same journal.
    for (const std::int64_t keep : {std::int64_t{0}, std::int64_t{1}, n / 3, n / 2 + 1, n - 1, n}) {
      for (int threads : {1, 2}) {
        EstimateJournal j = Prefix(full, keep);
        EstimateHooks h;
        h.journal = &j;
        c.threads = threads;
        const std::string at = what + ", resumed after " + std::to_string(keep) + " of " + std::to_string(n) + " on " +
                               std::to_string(threads) + " threads";
        ExpectSame(EstimateFailureProbability(k.systems, c, h), straight, at);
        ASSERT_EQ(j.stages.size(), full.stages.size()) << at;
        for (std::size_t s = 0; s < j.stages.size(); ++s) {
          EXPECT_EQ(j.stages[s].first, full.stages[s].first) << at;
          // The extra results of a last batch past the budget may differ in number by threads.
          const std::size_t common = std::min(j.stages[s].records.size(), full.stages[s].records.size());
          for (std::size_t r = 0; r < common; ++r) EXPECT_EQ(j.stages[s].records[r], full.stages[s].records[r]) << at;
        }
      }
    }
  }
}

TEST(EstimateJournal, AnInterruptedEstimateResumesToTheStraightOne) {
  for (const std::string m : {"mc", "is", "ams"}) {
    const Estimate straight = EstimateFailureProbability(Walk(12), Config(m, 30000, 2));
    EstimateJournal j;
    std::atomic<bool> cancel{false};
    int batches = 0;
    EstimateHooks hooks;
    hooks.journal = &j;
    hooks.cancel = &cancel;
    hooks.journaled = [&](const EstimateJournal&) {
      if (++batches == 2) cancel = true;
    };
    EXPECT_TRUE(EstimateFailureProbability(Walk(12), Config(m, 30000, 2), hooks).interrupted) << m;
    EXPECT_GT(j.Records(), 0) << m;
    cancel = false;
    hooks.journaled = nullptr;
    const Estimate resumed = EstimateFailureProbability(Walk(12), Config(m, 30000, 1), hooks);
    EXPECT_FALSE(resumed.interrupted) << m;
    ExpectSame(resumed, straight, m + ", interrupted then resumed");
  }
}

TEST(EstimateJournal, SpreadOverProcessesAResumedEstimateIsWhatOneProcessGives) {
  for (const std::string m : {"mc", "is", "ams"}) {
    EstimateJournal full;
    EstimateHooks hooks;
    hooks.journal = &full;
    const Estimate one = EstimateFailureProbability(Walk(12), Config(m, 30000, 2), hooks);
    constexpr int kSize = 3;
    std::vector<Estimate> got(kSize);
    std::vector<EstimateJournal> journals(kSize, Prefix(full, full.Records() / 2));
    OnProcesses(kSize, [&](EstimateHooks h, int r) {
      h.journal = &journals[static_cast<std::size_t>(r)];
      got[static_cast<std::size_t>(r)] = EstimateFailureProbability(Walk(12), Config(m, 30000, 1), h);
    });
    for (int r = 0; r < kSize; ++r) {
      ExpectSame(got[static_cast<std::size_t>(r)], one, m + ", process " + std::to_string(r));
      EXPECT_EQ(journals[static_cast<std::size_t>(r)].stages.size(), full.stages.size()) << m;
    }
  }
}

TEST(EstimateJournal, ARecordThatDoesNotFitTheEstimateIsAnInputError) {
  for (const std::string m : {"mc", "ams"}) {
    EstimateJournal full;
    EstimateHooks hooks;
    hooks.journal = &full;
    EstimateFailureProbability(Walk(12), Config(m, 20000, 2), hooks);
    ASSERT_FALSE(full.stages.empty());
    auto edited = [&](auto edit) {
      EstimateJournal j = full;
      j.origin = "ck.jsonl";
      edit(j.stages.back().records.front());
      EstimateHooks h;
      h.journal = &j;
      try {
        EstimateFailureProbability(Walk(12), Config(m, 20000, 2), h);
      } catch (const sim::InputError& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    EXPECT_NE(edited([](std::string& r) { r.pop_back(); }).find("ck.jsonl"), std::string::npos) << m;
    EXPECT_NE(edited([](std::string& r) { r += 'x'; }).find("past its end"), std::string::npos) << m;
    // Every byte of a record set to 0x7f: counts, kinds and probabilities out of range.
    EXPECT_NE(edited([](std::string& r) { r.assign(r.size(), '\x7f'); }).find("does not decode"), std::string::npos) << m;
  }
  // A journal of another estimate: its stage begins elsewhere.
  EstimateJournal j;
  j.stages.push_back({5, {}});
  EstimateHooks h;
  h.journal = &j;
  EXPECT_THROW(EstimateFailureProbability(Walk(12), Config("mc", 1000, 2), h), sim::InputError);
}

}  // namespace
}  // namespace mldm::ast
