// The systems of the search-quality benchmark (bench/search_quality.cpp, docs/AST.md "Which
// solver when"), each with its most likely failure known exactly. Header-only, so that the
// benchmark and the test of the optima (test/ast/solver_test.cpp) share them without a library.
//
// Every disturbance is standard normal, and a step's log-likelihood is the exact log-density of
// what it drew, so an episode's log-likelihood is -sum_t (D ln(2 pi) / 2 + |z_t|^2 / 2) over its
// steps (D dimensions a step). Write c = ln(2 pi) / 2 = 0.918939 for the cost of a step at the
// mode, per dimension.
//
// - Ring2d (radius R = 9, horizon 12): a 2D walk x_{t+1} = x_t + z_t from the origin that fails
//   once |x_t| >= R. A failure at step T needs |sum z_t| >= R, and sum |z_t|^2 >= R^2 / T with
//   equality for equal steps along one direction, so the best failure at T costs
//   T ln(2 pi) + R^2 / (2 T): T = 4: 17.477, T = 5: 17.289, T = 6: 17.777. Optimum -17.289
//   (T = 5; Ring2d::Optimum maximizes over T <= horizon).
// - Lock (k steps, a cut, a sign pattern s_t): step t must draw s_t z_t >= cut, or the episode
//   ends at once as a miss; surviving all k steps is the failure. The distance is the steps
//   still to survive. No drift opens it (the signs change from step to step, so a proposal
//   shared by every step, as the cross-entropy method fits by default, averages them away), and
//   a random episode opens it with probability (1 - Phi(cut))^k. The best failure draws every
//   z_t at the edge, s_t cut: log-likelihood -k (c + cut^2 / 2), a supremum (at cut = 0 it is not
//   attained: a draw of exactly 0 has probability 0). The benchmark's "needle" is k = 8,
//   cut = 1 (one random episode in 2.5 million opens it): optimum -11.352; its "lock100" is
//   k = 100, cut = 0 (2^-100): -91.894.
// - Drift (horizon H, bar b): a walk x_{t+1} = x_t + z_t from 0 that fails when, at its last step
//   H, x_H >= b. sum z_t >= b over H steps costs at least b^2 / (2 H) beyond H c, with equal
//   steps b / H: optimum -(H c + b^2 / (2 H)). The benchmark's "drift100" is H = 100, b = 30
//   (a 3-sigma end, 1 random episode in 740): -96.394.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ast/disturbance.h"
#include "ast/simulation.h"

namespace mldm::bench {

// ln(2 pi) / 2: the cost of one standard normal draw at its mode.
inline constexpr double kModeCost = 0.91893853320467274178;

// The common part: a copyable State, exact snapshots, proposals, and the values drawn. A
// derived system says how a step's values move the state (Apply: returns {event, done}), its
// distance to failure, and its dimensions.
template <typename State>
class QualitySystem : public ast::Simulation {
 public:
  explicit QualitySystem(int dims) {
    for (int d = 0; d < dims; ++d) nominal_.push_back({std::string("z").append(std::to_string(d)), 0.0, 1.0});
  }
  std::vector<ast::Disturbance> Disturbances() const override { return nominal_; }
  std::vector<std::string> EventKinds() const override { return {"failure"}; }
  void Reset(std::uint64_t) override { state_ = State{}; }
  ast::StepResult Step(std::uint64_t seed) override { return Advance(seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t seed, const ast::Proposal& proposal) override { return Advance(seed, &proposal); }
  std::span<const double> LastDisturbance() const override { return values_; }
  double Distance() const override { return DistanceOf(state_); }
  std::shared_ptr<const ast::SimState> Save() const override { return std::make_shared<Snapshot>(state_); }
  void Restore(const ast::SimState& s) override { state_ = dynamic_cast<const Snapshot&>(s).state; }

  // A step with the given values instead of sampled ones (tests: hand-built episodes).
  ast::StepResult StepWith(std::span<const double> z) {
    values_.assign(z.begin(), z.end());
    ast::StepResult r;
    for (double v : z) r.log_likelihood += ast::NormalLogDensity(v, 0.0, 1.0);
    r.proposal_log_likelihood = r.log_likelihood;
    return Finish(r);
  }

 protected:
  struct Outcome {
    bool event = false;
    bool done = false;
  };
  virtual Outcome Apply(State& s, std::span<const double> z) const = 0;
  virtual double DistanceOf(const State& s) const = 0;
  State state_;

 private:
  struct Snapshot : ast::SimState {
    explicit Snapshot(const State& s) : state(s) {}
    State state;
    std::size_t Bytes() const override { return sizeof(Snapshot); }
  };
  ast::StepResult Advance(std::uint64_t seed, const ast::Proposal* proposal) {
    const ast::DisturbanceSample d = ast::SampleDisturbance(seed, nominal_, proposal, values_);
    ast::StepResult r;
    r.log_likelihood = d.log_likelihood;
    r.proposal_log_likelihood = d.proposal_log_likelihood;
    return Finish(r);
  }
  ast::StepResult Finish(ast::StepResult r) {
    const Outcome o = Apply(state_, values_);
    r.event = o.event;
    r.done = o.event || o.done;
    r.distance = o.event ? 0.0 : DistanceOf(state_);
    return r;
  }
  std::vector<ast::Disturbance> nominal_;
  std::vector<double> values_;
};

struct Ring2dState {
  double x = 0.0, y = 0.0, max_r = 0.0;
  int t = 0;
};

class Ring2d final : public QualitySystem<Ring2dState> {
 public:
  Ring2d(double radius = 9.0, int horizon = 12) : QualitySystem(2), radius_(radius), horizon_(horizon) {}
  // The exact most likely failure's log-likelihood: max over T <= horizon of
  // -(T ln(2 pi) + R^2 / (2 T)).
  static double Optimum(double radius, int horizon, int* best_t = nullptr) {
    double best = -INFINITY;
    for (int t = 1; t <= horizon; ++t) {
      const double ll = -(2.0 * kModeCost * t + radius * radius / (2.0 * t));
      if (ll > best) {
        best = ll;
        if (best_t) *best_t = t;
      }
    }
    return best;
  }

 private:
  Outcome Apply(Ring2dState& s, std::span<const double> z) const override {
    s.x += z[0];
    s.y += z[1];
    ++s.t;
    s.max_r = std::max(s.max_r, std::hypot(s.x, s.y));
    return {s.max_r >= radius_, s.t >= horizon_};
  }
  double DistanceOf(const Ring2dState& s) const override { return std::max(0.0, radius_ - s.max_r); }
  double radius_;
  int horizon_;
};

struct LockState {
  int t = 0;  // steps survived
};

class Lock final : public QualitySystem<LockState> {
 public:
  // The sign step t must have: a fixed pattern, from a hash of t (so no drift fits it).
  static double Sign(int t) {
    std::uint64_t z = static_cast<std::uint64_t>(t) + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (z >> 17) & 1 ? 1.0 : -1.0;
  }
  Lock(int k, double cut) : QualitySystem(1), k_(k), cut_(cut) {}
  // The supremum of a failure's log-likelihood: every draw at its edge s_t cut.
  static double Optimum(int k, double cut) { return -k * (kModeCost + 0.5 * cut * cut); }

 private:
  Outcome Apply(LockState& s, std::span<const double> z) const override {
    if (Sign(s.t) * z[0] < cut_) return {false, true};  // the wrong way: the lock stays shut
    ++s.t;
    return {s.t >= k_, false};
  }
  double DistanceOf(const LockState& s) const override { return static_cast<double>(k_ - s.t); }
  int k_;
  double cut_;
};

struct DriftState {
  double x = 0.0;
  int t = 0;
};

class Drift final : public QualitySystem<DriftState> {
 public:
  Drift(int horizon, double bar) : QualitySystem(1), horizon_(horizon), bar_(bar) {}
  static double Optimum(int horizon, double bar) { return -(horizon * kModeCost + bar * bar / (2.0 * horizon)); }

 private:
  Outcome Apply(DriftState& s, std::span<const double> z) const override {
    s.x += z[0];
    ++s.t;
    const bool end = s.t >= horizon_;
    return {end && s.x >= bar_, end};
  }
  // How far x is below the bar, plus the share of the horizon still to go (so that it is above
  // 0 until the failure: the bar counts only at the end).
  double DistanceOf(const DriftState& s) const override {
    return std::max(0.0, bar_ - s.x) + static_cast<double>(horizon_ - s.t) / horizon_;
  }
  int horizon_;
  double bar_;
};

}  // namespace mldm::bench
