/// @file
/// The classic AST example (Lee et al.): a one-dimensional Gaussian random walk that fails when
/// it strays beyond a threshold. Small enough that every algorithm can be checked exactly.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ast/simulation.h"
#include "sim/config.h"

namespace mldm::ast {

/// x_0 = start, x_{t+1} = x_t + w_t with w_t ~ N(0, sigma^2); the event is |x_t| >= threshold
/// for some t <= horizon; the distance is threshold - max_{s <= t} |x_s| (0 at the event).
struct Walk1dParams {
  double start = 0.0;       ///< x_0
  double threshold = 10.0;  ///< the event: the walk gets this far from 0
  int horizon = 30;         ///< steps in an episode
  double sigma = 1.0;       ///< standard deviation of a step

  /// Throws sim::InputError (file "walk1d") unless |start| < threshold.
  void Validate() const;
};

/// Binds the parameters to `prefix + name` ("start", "threshold", "horizon", "sigma"), so that
/// registry.Set("threshold=12") sets one; unknown keys and bad values are sim::InputErrors
/// naming the key and the value.
void RegisterWalk1dParams(sim::ConfigRegistry& registry, Walk1dParams& params, const std::string& prefix = "");

/// The walk as a Simulation: one disturbance dimension, w_t, whose exact Gaussian log-density
/// is each step's log-likelihood; it accepts proposals and exposes w_t.
class Walk1d final : public Simulation {
 public:
  /// Validates `params`.
  explicit Walk1d(const Walk1dParams& params = {});

  std::vector<Disturbance> Disturbances() const override { return nominal_; }
  std::vector<std::string> EventKinds() const override { return {"crossing"}; }
  /// The walk has no randomness of its own: the seed is unused.
  void Reset(std::uint64_t seed) override;
  StepResult Step(std::uint64_t action_seed) override { return Advance(action_seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  StepResult StepUnder(std::uint64_t action_seed, const Proposal& proposal) override {
    return Advance(action_seed, &proposal);
  }
  std::span<const double> LastDisturbance() const override { return {&state_.last_step, 1}; }
  double Distance() const override;
  std::shared_ptr<const SimState> Save() const override;
  void Restore(const SimState& state) override;

  double x() const { return state_.x; }  ///< where the walk is, x_t
  int t() const { return state_.t; }     ///< the steps taken, t

 private:
  struct State : SimState {
    double x = 0.0;
    double max_abs_x = 0.0;
    int t = 0;
    double last_step = 0.0;  ///< the last disturbance w_t
    std::size_t Bytes() const override { return sizeof(State); }
  };
  StepResult Advance(std::uint64_t action_seed, const Proposal* proposal);

  Walk1dParams params_;
  std::vector<Disturbance> nominal_;
  State state_;
  std::vector<double> sample_;  ///< SampleDisturbance's output, kept to avoid an allocation a step
};

/// P(|x_t| >= threshold for some t <= horizon) for walk1d, x_0 = start, steps N(0, sigma^2), by
/// propagating the density of the walk not yet absorbed on a grid of `cells_per_sigma` cells per
/// sigma (midpoint-rule convolution). Independent of the simulator: the exact reference the
/// failure-probability estimators (ast/estimate.h) are checked against.
double Walk1dExactFailureProbability(double start, double threshold, int horizon, double sigma, int cells_per_sigma = 200);

}  // namespace mldm::ast
