// One set of checks run against every solver (as OMPL's PlannerTest does for planners):
// repeatability bit for bit, traces that replay, budgets kept; then what each one is for.
#include "ast/solver.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <ostream>
#include <sstream>
#include <tuple>

#include <gtest/gtest.h>

#include "ast/cem.h"
#include "ast/mcts.h"
#include "ast/walk1d.h"
#include "bench/search_quality_systems.h"
#include "sim/input.h"
#include "sim/rng.h"
#include "test_support.h"

namespace mldm::ast {
namespace {

struct Variant {
  std::string solver;
  bool per_step = false;
};

std::string Name(const ::testing::TestParamInfo<Variant>& info) {
  return info.param.solver + (info.param.per_step ? "_per_step" : "");
}
void PrintTo(const Variant& v, std::ostream* os) { *os << v.solver << (v.per_step ? " per step" : ""); }

class EverySolver : public ::testing::TestWithParam<Variant> {
 protected:
  SolverConfig Config(std::uint64_t seed, int iterations) const {
    SolverConfig c;
    c.seed = seed;
    c.budget.iterations = iterations;
    c.cem.per_step = GetParam().per_step;
    return c;
  }
  SolverResult Solve(const SolverConfig& c) const {
    Walk1d w;
    return MakeSolver(GetParam().solver, c)->Solve(w);
  }
};

TEST_P(EverySolver, SameSeedSameResultBitForBit) {
  const SolverResult a = Solve(Config(3, 1500)), b = Solve(Config(3, 1500));
  ASSERT_FALSE(a.failures.empty());
  testing::ExpectSameSearch(a, b);
  EXPECT_EQ(ToJson(SolverResult{a.failures, {}}).dump(), ToJson(SolverResult{b.failures, {}}).dump());
  const SolverResult other = Solve(Config(4, 1500));
  EXPECT_NE(a.failures.front().actions, other.failures.front().actions);
}

TEST_P(EverySolver, EveryFailureReplaysExactly) {
  const SolverResult r = Solve(Config(5, 1500));
  ASSERT_FALSE(r.failures.empty());
  EXPECT_LE(r.failures.size(), 10u);
  Walk1d w;
  for (std::size_t i = 0; i < r.failures.size(); ++i) {
    const Trace& t = r.failures[i];
    EXPECT_EQ(Replay(w, t), t);
    EXPECT_TRUE(t.event);
    EXPECT_EQ(t.event_kind, "crossing");
    EXPECT_EQ(t.distance, 0.0);
    if (i > 0) {
      EXPECT_GE(r.failures[i - 1].log_likelihood, t.log_likelihood);
    }
  }
  ASSERT_FALSE(r.stats.best_over_time.empty());
  EXPECT_EQ(r.stats.best_over_time.back().log_likelihood, r.failures.front().log_likelihood);
  for (std::size_t i = 1; i < r.stats.best_over_time.size(); ++i) {
    EXPECT_GT(r.stats.best_over_time[i].log_likelihood, r.stats.best_over_time[i - 1].log_likelihood);
    EXPECT_GE(r.stats.best_over_time[i].sim_steps, r.stats.best_over_time[i - 1].sim_steps);
  }
  EXPECT_GE(r.stats.failures_by_kind.at("crossing"), static_cast<std::int64_t>(r.failures.size()));
}

TEST_P(EverySolver, StopsAtTheFirstBudgetReached) {
  EXPECT_EQ(Solve(Config(1, 321)).stats.iterations, 321);
  SolverConfig c = Config(1, 0);
  c.budget.sim_steps = 5000;
  const Stats s = Solve(c).stats;
  // Checked between iterations: the last episode (at most 30 steps) finishes. An MCTS descent
  // that ends at a terminal node steps nothing and costs one unit.
  EXPECT_GE(s.sim_steps + s.terminal_revisits, 5000);
  EXPECT_LT(s.sim_steps + s.terminal_revisits, 5000 + 30);
  c.budget.iterations = 10;
  EXPECT_EQ(Solve(c).stats.iterations, 10);
  // A wall-clock budget ends too (how many iterations it allows is not repeatable).
  c = Config(1, 0);
  c.budget.seconds = 0.01;
  EXPECT_GE(Solve(c).stats.iterations, 1);
}

INSTANTIATE_TEST_SUITE_P(Ast, EverySolver,
                         ::testing::Values(Variant{"mcts"}, Variant{"random"}, Variant{"cem"}, Variant{"cem", true}), Name);

// The acceptance figure: on the classic walk (start 0, threshold 10, horizon 30, sigma 1) and
// the same number of simulator steps, MCTS finds more likely failures than random search,
// on the mean over five seeds (docs/AST.md lists the per-seed values).
TEST(Solvers, MctsFindsLikelierWalkFailuresThanRandomSearchForTheSameSteps) {
  double mcts_sum = 0.0, random_sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SolverConfig c;
    c.seed = seed;
    c.budget.iterations = 0;
    c.budget.sim_steps = 10000;
    Walk1d w;
    const SolverResult mcts = MakeSolver("mcts", c)->Solve(w);
    const SolverResult random = MakeSolver("random", c)->Solve(w);
    ASSERT_FALSE(mcts.failures.empty());
    ASSERT_FALSE(random.failures.empty());
    mcts_sum += mcts.failures.front().log_likelihood;
    random_sum += random.failures.front().log_likelihood;
  }
  EXPECT_GT(mcts_sum / 5, random_sum / 5 + 1.0) << "MCTS " << mcts_sum / 5 << ", random " << random_sum / 5;
}

TEST(Solvers, CemMovesItsProposalTowardFailureAndReportsNominalLikelihoods) {
  SolverConfig c;
  c.budget.iterations = 2000;
  Walk1d w;
  std::vector<Proposal> fitted;
  const SolverResult r = RunCem(w, c, &fitted);
  ASSERT_EQ(fitted.size(), 1u);
  // Failures at either side pull the mean off 0 toward one of them, steps well above the
  // 10 / 30 a failure at the horizon needs.
  EXPECT_GT(std::fabs(fitted[0].mean[0]), 0.5);
  ASSERT_FALSE(r.failures.empty());
  const Trace& best = r.failures.front();
  ASSERT_EQ(best.proposals.size(), best.actions.size());
  // The reported likelihoods are the nominal densities of the walk's increments.
  w.Reset(c.reset_seed);
  for (std::size_t t = 0; t < best.actions.size(); ++t) {
    w.StepUnder(best.actions[t], best.proposals[t]);
    EXPECT_EQ(best.log_likelihoods[t], NormalLogDensity(w.LastDisturbance()[0], 0.0, 1.0));
  }
  // Under the fitted proposal failures are common, not one in ten as under the nominal.
  EXPECT_GT(r.stats.failures_by_kind.at("crossing"), 2000 / 2);
}

TEST(Solvers, CemNeedsASimulationThatAcceptsProposals) {
  testing::TwoStep sim;
  EXPECT_THROW(MakeSolver("cem", SolverConfig{})->Solve(sim), sim::InputError);
}

TEST(SolverConfig, ParametersBySetAndValidation) {
  SolverConfig c;
  sim::ConfigRegistry registry;
  RegisterSolverConfig(registry, c);
  registry.Set("ast.mcts.k=0.5");
  registry.Set("ast.cem.per_step=true");
  registry.Set("ast.budget.sim_steps=300");
  EXPECT_EQ(c.mcts.k, 0.5);
  EXPECT_TRUE(c.cem.per_step);
  EXPECT_EQ(c.budget.sim_steps, 300);
  EXPECT_THROW(registry.Set("ast.mcts.kk=1"), sim::InputError);
  EXPECT_THROW(registry.Set("ast.mcts.alpha=2"), sim::InputError);
  EXPECT_THROW(registry.Set("ast.top_k=0"), sim::InputError);
  SolverConfig bad;
  bad.mcts.c = std::nan("");
  EXPECT_THROW(MakeSolver("mcts", bad), sim::InputError);
  try {
    MakeSolver("annealing", SolverConfig{});
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("annealing"), std::string::npos);
  }
  for (const auto& name : SolverNames()) EXPECT_EQ(MakeSolver(name, SolverConfig{})->Name(), name);
}

TEST(SolverConfig, DocsListEveryParameterWithItsDefault) {
  std::ifstream in(std::string(MLDM_SOURCE_DIR) + "/docs/AST.md");
  std::stringstream doc;
  doc << in.rdbuf();
  SolverConfig c;
  sim::ConfigRegistry solver;
  RegisterSolverConfig(solver, c);
  EXPECT_NE(doc.str().find(solver.MarkdownTable()), std::string::npos)
      << "docs/AST.md: update the solver parameter table to\n" << solver.MarkdownTable();
  Walk1dParams w;
  sim::ConfigRegistry walk;
  RegisterWalk1dParams(walk, w);
  EXPECT_NE(doc.str().find(walk.MarkdownTable()), std::string::npos)
      << "docs/AST.md: update the walk1d parameter table to\n" << walk.MarkdownTable();
}


// A budget that is only steps (or only seconds) is exactly that: no hidden iteration limit. And
// every iteration costs a unit of it, so that MCTS revisiting a terminal node again and again
// (one child a node with widening exponent 0: a single path, soon ended) still stops.
TEST(Solvers, AStepBudgetAloneBoundsTheWork) {
  SolverConfig c;
  EXPECT_TRUE(c.budget.Unset());
  EXPECT_EQ(c.budget.IterationLimit(), Budget::kDefaultIterations);
  Walk1d w;
  const SolverResult d = MakeSolver("random", c)->Solve(w);
  EXPECT_EQ(d.stats.iterations, Budget::kDefaultIterations);
  c.budget.sim_steps = 50000;  // far more than 1000 walks of 30 steps
  EXPECT_EQ(c.budget.IterationLimit(), 0);
  for (const std::string& name : SolverNames()) {
    const SolverResult r = MakeSolver(name, c)->Solve(w);
    EXPECT_GT(r.stats.iterations, Budget::kDefaultIterations) << name;
    EXPECT_GE(r.stats.sim_steps + r.stats.terminal_revisits, 50000) << name;
    EXPECT_LT(r.stats.sim_steps, 50000 + 100) << name;  // stopped within an episode of the budget
  }
  SolverConfig narrow;
  narrow.budget.sim_steps = 5000;
  narrow.mcts.alpha = 0.0;
  narrow.mcts.k = 1.0;
  const SolverResult m = MakeSolver("mcts", narrow)->Solve(w);
  EXPECT_GT(m.stats.terminal_revisits, 0);
  EXPECT_GE(m.stats.sim_steps + m.stats.terminal_revisits, 5000);
  EXPECT_LT(m.stats.sim_steps + m.stats.terminal_revisits, 5000 + 100);
}

// The search-quality benchmark's systems (bench/search_quality_systems.h): each stated optimum
// is what a hand-built episode at the optimum reaches, and no other episode does better.
TEST(QualitySystems, StatedOptimaAreReachedAndNotBeaten) {
  using bench::kModeCost;
  // walk1d: -(T c + R^2 / (2 T)) at its best T, 7, over every T to the horizon.
  double walk_best = -INFINITY;
  for (int t = 1; t <= 30; ++t) walk_best = std::max(walk_best, -(t * kModeCost + 100.0 / (2.0 * t)));
  EXPECT_NEAR(walk_best, -13.575, 5e-4);
  EXPECT_EQ(walk_best, -(7 * kModeCost + 100.0 / 14.0));

  // Ring2d: -17.289 at T = 5; five equal steps outward reach the ring with exactly that.
  int best_t = 0;
  const double ring = bench::Ring2d::Optimum(9.0, 12, &best_t);
  EXPECT_NEAR(ring, -17.289, 5e-4);
  EXPECT_EQ(best_t, 5);
  EXPECT_NEAR(ring, -(5 * std::log(2 * std::numbers::pi) + 81.0 / 10.0), 1e-12);
  {
    bench::Ring2d sim;
    sim.Reset(0);
    const double a = 9.0 / 5.0 / std::sqrt(2.0) * (1 + 1e-12);
    double ll = 0.0;
    StepResult r;
    for (int t = 0; t < 5; ++t) {
      const double z[2] = {a, a};
      r = sim.StepWith(z);
      ll += r.log_likelihood;
      EXPECT_EQ(r.event, t == 4) << t;
    }
    EXPECT_NEAR(ll, ring, 1e-9);
  }
  // Brute force: random step sequences of every length, scaled to end exactly on the ring,
  // are never likelier than the bound for their length (nor than the optimum).
  sim::Rng rng(7);
  for (int trial = 0; trial < 20000; ++trial) {
    const int t = 1 + static_cast<int>(rng.Below(12));
    std::vector<double> zx(static_cast<std::size_t>(t)), zy(zx.size());
    double sx = 0.0, sy = 0.0;
    for (int i = 0; i < t; ++i) {
      zx[static_cast<std::size_t>(i)] = rng.Normal(1.0, 1.0);
      zy[static_cast<std::size_t>(i)] = rng.Normal(0.0, 1.0);
      sx += zx[static_cast<std::size_t>(i)];
      sy += zy[static_cast<std::size_t>(i)];
    }
    const double scale = 9.0 / std::hypot(sx, sy);
    double ll = 0.0;
    for (int i = 0; i < t; ++i)
      ll += NormalLogDensity(scale * zx[static_cast<std::size_t>(i)], 0, 1) + NormalLogDensity(scale * zy[static_cast<std::size_t>(i)], 0, 1);
    ASSERT_LE(ll, -(2.0 * kModeCost * t + 81.0 / (2.0 * t)) + 1e-9) << t;
    ASSERT_LE(ll, ring + 1e-9);
  }

  // Lock: every draw at its edge s_t cut opens it at step k with exactly the optimum; one draw
  // the wrong side of the edge ends the episode without a failure.
  for (const auto& [k, cut, expected] : {std::tuple{8, 1.0, -11.352}, {100, 0.0, -91.894}}) {
    const double optimum = bench::Lock::Optimum(k, cut);
    EXPECT_NEAR(optimum, expected, 5e-4);
    bench::Lock sim(k, cut);
    sim.Reset(0);
    double ll = 0.0;
    StepResult r;
    for (int t = 0; t < k; ++t) {
      const double z = bench::Lock::Sign(t) * cut;
      r = sim.StepWith(std::span<const double>(&z, 1));
      ll += r.log_likelihood;
      ASSERT_EQ(r.event, t == k - 1) << t;
      ASSERT_FALSE(r.done && t < k - 1) << t;
    }
    EXPECT_NEAR(ll, optimum, 1e-9);
    sim.Reset(0);
    const double wrong = -bench::Lock::Sign(0) * (cut + 0.1);
    r = sim.StepWith(std::span<const double>(&wrong, 1));
    EXPECT_TRUE(r.done);
    EXPECT_FALSE(r.event);
    EXPECT_EQ(r.distance, k);
  }
  // The pattern is not a drift: both signs, about as often, in the first 100 steps.
  int plus = 0;
  for (int t = 0; t < 100; ++t) plus += bench::Lock::Sign(t) > 0;
  EXPECT_GT(plus, 35);
  EXPECT_LT(plus, 65);

  // Drift: equal steps b / H end on the bar at step H with the optimum; a hair less misses.
  const double drift = bench::Drift::Optimum(100, 30.0);
  EXPECT_NEAR(drift, -96.394, 5e-4);
  for (const double f : {1.0 + 1e-12, 1.0 - 1e-6}) {
    bench::Drift sim(100, 30.0);
    sim.Reset(0);
    double ll = 0.0;
    StepResult r;
    for (int t = 0; t < 100; ++t) {
      const double z = 0.3 * f;
      r = sim.StepWith(std::span<const double>(&z, 1));
      ll += r.log_likelihood;
      ASSERT_EQ(r.done, t == 99);
    }
    EXPECT_EQ(r.event, f > 1.0);
    if (r.event) EXPECT_NEAR(ll, drift, 1e-9);
    else EXPECT_GT(r.distance, 0.0);
  }
}

}  // namespace
}  // namespace mldm::ast
