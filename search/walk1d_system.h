/// @file
/// walk1d (ast/walk1d.h) as a search::System: the classic random walk with a trajectory
/// fingerprint and its crossing's step and value, so that stress, case files and replay treat
/// it exactly as they treat the robot.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ast/walk1d.h"
#include "search/system.h"

namespace mldm::search {

class Walk1dSystem final : public System {
 public:
  /// Validates `params` (sim::InputError, file "walk1d").
  explicit Walk1dSystem(const ast::Walk1dParams& params = {});

  std::string Kind() const override { return "walk1d"; }
  std::vector<ast::Disturbance> Disturbances() const override { return walk_.Disturbances(); }
  std::vector<std::string> EventKinds() const override { return walk_.EventKinds(); }
  void Reset(std::uint64_t seed) override;
  ast::StepResult Step(std::uint64_t action_seed) override { return After(walk_.Step(action_seed)); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    return After(walk_.StepUnder(action_seed, proposal));
  }
  std::span<const double> LastDisturbance() const override { return walk_.LastDisturbance(); }
  double Distance() const override { return walk_.Distance(); }
  std::shared_ptr<const ast::SimState> Save() const override;
  void Restore(const ast::SimState& state) override;
  /// A hash of the start and of the walk's value after every step, bit for bit.
  std::uint64_t TrajectoryFingerprint() const override { return fingerprint_; }
  /// time_s: the step (1-based) at which |x| reached the threshold; x: the walk's value then.
  EventInfo Event() const override { return event_; }
  /// "up" when the walk is at or above 0 (it crossed +threshold), "down" below.
  std::string FailureState() const override { return walk_.x() >= 0.0 ? "up" : "down"; }

  const ast::Walk1dParams& params() const { return params_; }
  double x() const { return walk_.x(); }
  int t() const { return walk_.t(); }

 private:
  struct State;
  ast::StepResult After(const ast::StepResult& r);

  ast::Walk1dParams params_;
  ast::Walk1d walk_;
  std::uint64_t fingerprint_ = 0;
  EventInfo event_;
};

}  // namespace mldm::search
