// The failure-probability estimators (search/estimate.h): interval formulas against known
// values, importance weights on a Gaussian tail, splitting and the others on walk1d against
// the exact answer within tolerances from their own variance estimates, and determinism.
#include "search/estimate.h"

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "ast/disturbance.h"
#include "ast/walk1d.h"
#include "sim/input.h"
#include "sim/stats.h"

namespace mldm::search {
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

SimulationFactory Walk(double threshold) {
  ast::Walk1dParams p;
  p.threshold = threshold;
  return [p] { return std::make_unique<ast::Walk1d>(p); };
}

EstimateConfig Config(const std::string& method, std::int64_t budget, int threads = 2) {
  EstimateConfig c;
  c.method = method;
  c.budget_steps = budget;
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
  // No failure: the one-sided bound, 1 - 0.05^(1/n) (the "rule of three" for large n).
  a = ClopperPearson(0, 1000);
  EXPECT_EQ(a.lo, 0.0);
  EXPECT_NEAR(a.hi, 1.0 - std::pow(0.05, 1e-3), 1e-15);
  EXPECT_NEAR(a.hi * 1000, 3.0, 0.01);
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
      EXPECT_EQ(p.budget_steps, 10000000);
      if (++batches == 3) cancel = true;  // stops the fourth batch
    };
    const Estimate e = EstimateFailureProbability(Walk(12), Config(m, 10000000, 2), hooks);
    EXPECT_TRUE(e.interrupted) << m;
    EXPECT_EQ(batches, 3) << m;
    EXPECT_GT(e.sim_steps, 0) << m;
    EXPECT_LT(e.sim_steps, 10000000) << m;
    EXPECT_GE(live.load(), e.sim_steps) << m;
    EXPECT_FALSE(e.warnings.empty());
    // The same as an estimate given just the steps the interrupted one used.
    const Estimate same = EstimateFailureProbability(Walk(12), Config(m, e.sim_steps, 2));
    EXPECT_FALSE(same.interrupted);
    EXPECT_EQ(same.p, e.p) << m;
    EXPECT_EQ(same.sim_steps, e.sim_steps) << m;
    EXPECT_EQ(same.episodes, e.episodes) << m;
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
  c.budget_steps = 0;
  EXPECT_THROW(c.Validate(), sim::InputError);
  c = EstimateConfig{};
  c.ams_particles = 1;
  EXPECT_THROW(c.Validate(), sim::InputError);
}

}  // namespace
}  // namespace mldm::search
