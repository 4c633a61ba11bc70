// For the AST tests: a small simulation with a known answer, and the comparison of two
// searches that must be the same.
#pragma once

#include <memory>

#include <gtest/gtest.h>

#include "ast/simulation.h"
#include "ast/solver.h"

namespace mldm::ast::testing {

// Two steps and always a failure at the second: the first step's log-likelihood is a known
// function of its seed, the second's is 0. So the value of a first action is exactly
// FirstStepLogLikelihood(seed), and the best episode starts with the best first seed tried.
// `scale` multiplies that log-likelihood (and so every return): a scale-free UCB must not care.
class TwoStep final : public Simulation {
 public:
  explicit TwoStep(double scale = 1.0) : scale_(scale) {}
  static double FirstStepLogLikelihood(std::uint64_t seed) { return -static_cast<double>(seed % 100000) / 10000.0; }

  std::vector<Disturbance> Disturbances() const override { return {{"choice", 0.0, 1.0}}; }
  std::vector<std::string> EventKinds() const override { return {"second_step"}; }
  void Reset(std::uint64_t) override { t_ = 0; }
  StepResult Step(std::uint64_t seed) override {
    ++t_;
    StepResult r;
    r.log_likelihood = t_ == 1 ? scale_ * FirstStepLogLikelihood(seed) : 0.0;
    r.proposal_log_likelihood = r.log_likelihood;
    r.event = r.done = t_ == 2;
    r.distance = Distance();
    return r;
  }
  double Distance() const override { return t_ >= 2 ? 0.0 : 1.0; }
  std::shared_ptr<const SimState> Save() const override { return std::make_shared<State>(t_); }
  void Restore(const SimState& s) override { t_ = dynamic_cast<const State&>(s).t; }

 private:
  struct State : SimState {
    explicit State(int t_in) : t(t_in) {}
    int t;
  };
  double scale_;
  int t_ = 0;
};

// Everything of two results but the wall time; the replay figures too unless told not to
// (a memory cap changes them and nothing else).
inline void ExpectSameSearch(const SolverResult& a, const SolverResult& b, bool same_replays = true) {
  EXPECT_EQ(a.failures, b.failures);
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
  EXPECT_EQ(a.stats.sim_steps, b.stats.sim_steps);
  EXPECT_EQ(a.stats.failures_by_kind, b.stats.failures_by_kind);
  EXPECT_EQ(a.stats.best_over_time, b.stats.best_over_time);
  EXPECT_EQ(a.stats.tree_nodes, b.stats.tree_nodes);
  if (same_replays) {
    EXPECT_EQ(a.stats.replay_steps, b.stats.replay_steps);
    EXPECT_EQ(a.stats.stored_snapshots, b.stats.stored_snapshots);
  }
}

}  // namespace mldm::ast::testing
