// A user's own system under AST: adaptive cruise control behind a lead car whose braking and
// the gap sensor's noise are the disturbances. Runs every solver; exits non-zero unless MCTS
// and the cross-entropy method find a collision that replays. Random search is not expected
// to: at this budget the collision is too rare to stumble on, which is why AST exists. Then
// estimates the probability of a collision. It links mldm::ast alone: no robot, no Box2D.
// Arguments key=value set solver parameters (e.g. mcts.c=0.5, budget.sim_steps=50000).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>

#include "ast/estimate.h"
#include "ast/solver.h"
#include "ast/trace.h"
#include "sim/config.h"

namespace {

using namespace mldm;

// The ego car follows the lead car 1 s behind, judging the gap by a noisy sensor, and can
// brake at only 3 m/s2 (a wet road): a lead car that brakes harder for long enough is hit.
class CruiseControl final : public ast::Simulation {
 public:
  std::vector<ast::Disturbance> Disturbances() const override { return nominal_; }
  std::vector<std::string> EventKinds() const override { return {"collision"}; }

  void Reset(std::uint64_t) override { state_ = State{}; }
  ast::StepResult Step(std::uint64_t action_seed) override { return Advance(action_seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    return Advance(action_seed, &proposal);
  }
  std::span<const double> LastDisturbance() const override { return state_.disturbance; }
  double Distance() const override { return std::max(0.0, state_.min_gap_m); }

  std::shared_ptr<const ast::SimState> Save() const override { return std::make_shared<State>(state_); }
  void Restore(const ast::SimState& state) override { state_ = dynamic_cast<const State&>(state); }

 private:
  static constexpr double kDt = 0.5;  // s
  static constexpr int kHorizon = 40;

  struct State : ast::SimState {
    double gap_m = 10.0, ego_mps = 15.0, lead_mps = 15.0, min_gap_m = 10.0;
    int step = 0;
    std::vector<double> disturbance = {0.0, 0.0};  // lead acceleration, gap sensor error
  };

  ast::StepResult Advance(std::uint64_t action_seed, const ast::Proposal* proposal) {
    const ast::DisturbanceSample sample = ast::SampleDisturbance(action_seed, nominal_, proposal, state_.disturbance);
    const double lead_accel = state_.disturbance[0], measured_gap = state_.gap_m + state_.disturbance[1];
    const double wanted_gap = 2.0 + 1.0 * state_.ego_mps;
    const double accel = std::clamp(0.4 * (measured_gap - wanted_gap) + 0.8 * (state_.lead_mps - state_.ego_mps), -3.0, 2.0);
    state_.lead_mps = std::max(0.0, state_.lead_mps + lead_accel * kDt);
    state_.ego_mps = std::max(0.0, state_.ego_mps + accel * kDt);
    state_.gap_m += (state_.lead_mps - state_.ego_mps) * kDt;
    state_.min_gap_m = std::min(state_.min_gap_m, state_.gap_m);
    ++state_.step;
    ast::StepResult r;
    r.log_likelihood = sample.log_likelihood;
    r.proposal_log_likelihood = sample.proposal_log_likelihood;
    r.event = state_.gap_m <= 0.0;
    r.done = r.event || state_.step >= kHorizon;
    r.distance = Distance();
    return r;
  }

  const std::vector<ast::Disturbance> nominal_ = {{"lead_accel_mps2", 0.0, 2.0}, {"gap_noise_m", 0.0, 0.5}};
  State state_;
};

}  // namespace

int main(int argc, char** argv) try {
  ast::SolverConfig config;
  config.budget.iterations = 0;
  config.budget.sim_steps = 100000;
  // MCTS's defaults as they are: UCB's constant is dimensionless (Q normalized among siblings),
  // so it needs no tuning to the metres of gap that misses are penalized by.
  sim::ConfigRegistry registry;
  ast::RegisterSolverConfig(registry, config, "");
  for (int i = 1; i < argc; ++i) registry.Set(argv[i]);

  int failed_checks = 0;
  for (const std::string& name : ast::SolverNames()) {
    CruiseControl sim;
    const ast::SolverResult result = ast::MakeSolver(name, config)->Solve(sim);
    const auto found = result.stats.failures_by_kind.count("collision") ? result.stats.failures_by_kind.at("collision") : 0;
    std::printf("%-7s %8lld steps  %6lld collisions", name.c_str(), static_cast<long long>(result.stats.sim_steps),
                static_cast<long long>(found));
    if (result.failures.empty()) {
      std::printf("  none found\n");
      if (name != "random") ++failed_checks;
      continue;
    }
    const ast::Trace& best = result.failures.front();
    // A failure is a test case: replaying its actions must give it again.
    const bool replays = ast::Replay(sim, best) == best;
    std::printf("  most likely: log-likelihood %.2f at step %zu%s\n", best.log_likelihood, best.EventStep(),
                replays ? "" : " (DOES NOT REPLAY)");
    if (!replays) ++failed_checks;
  }
  // The probability of a collision under the nominal disturbances, by importance sampling
  // (a proposal fitted by the cross-entropy method), with a 95% interval: from mldm::ast alone,
  // like the search above. (Splitting needs a distance that separates the episodes from their
  // start; here every episode begins at its closest gap, 10 m, and its runs die out.)
  ast::EstimateConfig estimate;
  estimate.method = "is";
  estimate.budget.sim_steps = 2000000;
  const ast::Estimate e = ast::EstimateFailureProbability([] { return std::make_unique<CruiseControl>(); }, estimate);
  std::printf("is      %8lld steps  P(collision) = %.3g, 95%% interval [%.3g, %.3g]\n", static_cast<long long>(e.sim_steps), e.p,
              e.ci_low, e.ci_high);
  for (const std::string& w : e.warnings) std::printf("  warning: %s\n", w.c_str());
  if (!(e.ci_low <= e.p && e.p <= e.ci_high && e.p > 0.0)) ++failed_checks;
  return failed_checks == 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "custom_simulation: %s\n", e.what());
  return 2;
}
