/// @file
/// Small systems whose failure probabilities are known exactly, to check estimators and solvers
/// against (test/search/estimate_test.cpp, bench/estimate_coverage.cpp). Each draws one standard
/// normal z a step and keeps its state in a value; they differ in how z moves it and in their
/// distance to failure, chosen to be hard for splitting in a way walk1d is not:
///
/// - Ladder: discrete, tied distances. A counter climbs by one when z > cut and fails on
///   reaching `top` within `horizon` steps; the distance is the climbs still missing, so whole
///   groups of particles tie at every level. P = P(Binomial(horizon, q) >= top), q = P(z > cut).
/// - ReturningWalk: a distance that rises again. x += z, a failure once |x| >= threshold within
///   `horizon` steps, the distance threshold - |x| of where the walk is now, which grows whenever
///   it turns back. The event is walk1d's (start 0, sigma 1), and so is the exact answer
///   (ast::Walk1dExactFailureProbability).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ast/simulation.h"

namespace mldm::ast {

/// The common part: state (x, steps, failed), exact snapshots, proposals and the values drawn.
class OneDimensionSystem : public Simulation {
 public:
  std::vector<Disturbance> Disturbances() const override { return {{"z", 0.0, 1.0}}; }
  std::vector<std::string> EventKinds() const override { return {"failure"}; }
  void Reset(std::uint64_t seed) override;
  StepResult Step(std::uint64_t action_seed) override { return Advance(action_seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  StepResult StepUnder(std::uint64_t action_seed, const Proposal& proposal) override { return Advance(action_seed, &proposal); }
  std::span<const double> LastDisturbance() const override { return values_; }
  double Distance() const override { return state_.failed ? 0.0 : DistanceAt(state_.x); }
  std::shared_ptr<const SimState> Save() const override;
  void Restore(const SimState& state) override;

 protected:
  virtual double Move(double x, double z) const = 0;  ///< the state after a step of z from x
  virtual bool Fails(double x) const = 0;             ///< whether x is a failure
  virtual double DistanceAt(double x) const = 0;      ///< the distance to failure at x (not failed)
  virtual int Horizon() const = 0;                    ///< the steps of an episode, at most

 private:
  struct State {
    double x = 0.0;
    int steps = 0;
    bool failed = false;
  };
  struct Snapshot;
  StepResult Advance(std::uint64_t action_seed, const Proposal* proposal);
  State state_;
  std::vector<double> values_;
};

/// Ladder (above): climbs by one when z > `cut`, fails on reaching `top` within `horizon` steps.
class Ladder final : public OneDimensionSystem {
 public:
  /// The counter starts at 0 and climbs to `top` in `horizon` steps at most.
  Ladder(int top, int horizon, double cut) : top_(top), horizon_(horizon), cut_(cut) {}
  ///@{
  /// q = P(z > cut), and the exact P(Binomial(horizon, q) >= top).
  static double ClimbProbability(double cut);
  static double Exact(int top, int horizon, double cut);
  ///@}

 private:
  double Move(double x, double z) const override { return x + (z > cut_ ? 1.0 : 0.0); }
  bool Fails(double x) const override { return x >= top_; }
  double DistanceAt(double x) const override { return top_ - x; }
  int Horizon() const override { return horizon_; }
  int top_, horizon_;
  double cut_;
};

/// ReturningWalk (above): x += z from 0, a failure once |x| >= `threshold` within `horizon` steps.
class ReturningWalk final : public OneDimensionSystem {
 public:
  /// The walk from x = 0, for `horizon` steps at most.
  ReturningWalk(double threshold, int horizon) : threshold_(threshold), horizon_(horizon) {}

 private:
  double Move(double x, double z) const override { return x + z; }
  bool Fails(double x) const override;
  double DistanceAt(double x) const override;
  int Horizon() const override { return horizon_; }
  double threshold_;
  int horizon_;
};

}  // namespace mldm::ast
