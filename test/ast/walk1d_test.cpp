#include "ast/walk1d.h"

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::ast {
namespace {

TEST(Walk1d, EachStepsLogLikelihoodIsTheGaussianDensityOfItsIncrement) {
  Walk1dParams params;
  params.sigma = 1.5;
  Walk1d w(params);
  w.Reset(1);
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    const double before = w.x();
    const StepResult r = w.Step(seed);
    const double dx = w.LastDisturbance()[0];
    EXPECT_EQ(w.x(), before + dx);
    const double closed = -dx * dx / (2 * 1.5 * 1.5) - std::log(1.5 * std::sqrt(2 * std::numbers::pi));
    EXPECT_NEAR(r.log_likelihood, closed, 1e-12);
    EXPECT_EQ(r.proposal_log_likelihood, r.log_likelihood);
  }
}

TEST(Walk1d, EventAtTheThresholdAndDistanceFromTheLargestExcursion) {
  Walk1dParams params;
  params.threshold = 2.0;
  params.horizon = 1000;
  Walk1d w(params);
  w.Reset(0);
  EXPECT_EQ(w.Distance(), 2.0);
  double max_abs = 0.0;
  std::uint64_t seed = 0;
  StepResult r;
  do {
    r = w.Step(seed++);
    max_abs = std::max(max_abs, std::fabs(w.x()));
    if (!r.event) {
      EXPECT_DOUBLE_EQ(r.distance, 2.0 - max_abs);
    }
  } while (!r.done);
  EXPECT_TRUE(r.event);
  EXPECT_GE(std::fabs(w.x()), 2.0);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_EQ(w.EventKinds().at(static_cast<std::size_t>(r.event_kind)), "crossing");
}

TEST(Walk1d, EndsAtTheHorizonWithoutAnEvent) {
  Walk1dParams params;
  params.threshold = 1e6;
  params.horizon = 7;
  Walk1d w(params);
  w.Reset(0);
  for (int t = 1; t <= 7; ++t) {
    const StepResult r = w.Step(static_cast<std::uint64_t>(t));
    EXPECT_FALSE(r.event);
    EXPECT_EQ(r.done, t == 7);
  }
}

TEST(Walk1d, RestoreIsExactAndSnapshotsDoNotChange) {
  Walk1d w;
  w.Reset(0);
  sim::Rng rng(5);
  for (int i = 0; i < 5; ++i) w.Step(rng.NextU64());
  const auto snapshot = w.Save();
  std::vector<std::uint64_t> seeds;
  std::vector<StepResult> results;
  std::vector<double> xs;
  for (int i = 0; i < 10; ++i) {
    seeds.push_back(rng.NextU64());
    results.push_back(w.Step(seeds.back()));
    xs.push_back(w.x());
    if (results.back().done) break;
  }
  const auto later = w.Save();
  // Restored twice, in between another state: the same steps give the same results, bit for bit.
  for (int round = 0; round < 2; ++round) {
    w.Restore(*snapshot);
    EXPECT_EQ(w.t(), 5);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const StepResult r = w.Step(seeds[i]);
      EXPECT_EQ(r.log_likelihood, results[i].log_likelihood);
      EXPECT_EQ(r.distance, results[i].distance);
      EXPECT_EQ(r.event, results[i].event);
      EXPECT_EQ(r.done, results[i].done);
      EXPECT_EQ(w.x(), xs[i]);
    }
    w.Restore(*later);
    EXPECT_EQ(w.x(), xs.back());
  }
}

TEST(Walk1d, StepsUnderAProposalWithBothLikelihoods) {
  Walk1d w;
  w.Reset(0);
  ASSERT_TRUE(w.AcceptsProposal());
  const Proposal q{{2.0}, {0.5}};
  const StepResult r = w.StepUnder(9, q);
  const double dx = w.LastDisturbance()[0];
  EXPECT_NEAR(r.log_likelihood, NormalLogDensity(dx, 0.0, 1.0), 0.0);
  EXPECT_NEAR(r.proposal_log_likelihood, NormalLogDensity(dx, 2.0, 0.5), 0.0);
}

TEST(Walk1d, ParametersBySetWithErrorsNamingKeyAndValue) {
  Walk1dParams params;
  sim::ConfigRegistry registry;
  RegisterWalk1dParams(registry, params);
  registry.Set("start=1.5");
  registry.Set("threshold=12");
  registry.Set("horizon=40");
  registry.Set("sigma=0.5");
  EXPECT_EQ(params.start, 1.5);
  EXPECT_EQ(params.threshold, 12.0);
  EXPECT_EQ(params.horizon, 40);
  EXPECT_EQ(params.sigma, 0.5);
  auto message_of = [&](const std::string& assignment) {
    try {
      registry.Set(assignment);
    } catch (const sim::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const auto& [assignment, key, value] :
       {std::tuple<std::string, std::string, std::string>{"thresold=3", "thresold", "3"},
        {"sigma=-1", "sigma", "-1"},
        {"horizon=abc", "horizon", "abc"},
        {"horizon=2.5", "horizon", "2.5"}}) {
    const std::string m = message_of(assignment);
    EXPECT_NE(m.find("'" + key + "'"), std::string::npos) << m;
    EXPECT_NE(m.find(value), std::string::npos) << m;
  }
  params.start = 12;
  EXPECT_THROW(Walk1d{params}, sim::InputError);
}

}  // namespace
}  // namespace mldm::ast
