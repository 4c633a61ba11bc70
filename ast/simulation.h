/// @file
/// The extension point of adaptive stress testing: a system under test whose randomness is
/// drawn one step at a time from a 64-bit seed, the action that the solvers search over.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ast/disturbance.h"

namespace mldm::ast {

/// What one step did.
struct StepResult {
  /// How likely this step's disturbance is under the nominal distribution: the quantity AST
  /// maximizes (summed over steps) and ranks failures by. For a system whose disturbance is the
  /// values it samples, their log-density; a system may instead charge what the values do (the
  /// robot charges a rare event the log of its probability, docs/AST.md), as long as it is a
  /// log-probability of the step's outcome under the nominal.
  double log_likelihood = 0.0;
  /// log p(x) of the values x sampled in this step (Simulation::LastDisturbance) under the
  /// nominal distribution: what importance sampling weights by, against proposal_log_likelihood.
  /// NaN (the default): the same as log_likelihood. See SampleLogDensity.
  double sample_log_density = std::numeric_limits<double>::quiet_NaN();
  /// log q(x) under the distribution x was sampled from: equal to the sample's nominal
  /// log-density for a nominal step, the proposal's density under Simulation::StepUnder.
  double proposal_log_likelihood = 0.0;
  bool event = false;   ///< a failure happened in this step
  int event_kind = 0;   ///< when event: an index into Simulation::EventKinds()
  bool done = false;    ///< the episode ended (at its horizon, or by the event)
  double distance = 0;  ///< Simulation::Distance() after the step: > 0 until a failure, 0 at one

  /// log p(x) of the values sampled: sample_log_density, or log_likelihood if it is not set.
  double SampleLogDensity() const { return std::isnan(sample_log_density) ? log_likelihood : sample_log_density; }
};

/// A simulation's whole state, opaque to the solvers. Each simulation derives its own.
class SimState {
 public:
  virtual ~SimState() = default;
  /// The bytes this snapshot holds of its own (beyond what it shares with earlier snapshots), as
  /// best the system can tell; the MCTS memory cap ast.mcts.max_snapshot_mb adds them up. 0 (the
  /// default): unknown, so only the count cap ast.mcts.max_snapshots applies.
  virtual std::size_t Bytes() const { return 0; }
};

/// A simulation for AST. The contract the solvers rely on:
///
/// - Determinism. After Reset(s), the same sequence of Step seeds (and proposals) gives the same
///   results, bit for bit, every time and on every run: no global random generator, no clock,
///   no dependence on the address or the thread. Any randomness of the system that the actions
///   do not drive is drawn from streams seeded by the Reset seed.
/// - Seed actions. Step(seed) samples the step's disturbance from a generator seeded with
///   `seed` alone (SampleDisturbance does that), so a seed stands for one disturbance.
/// - Exact snapshots. Restore(*Save()) puts the simulation back into exactly the state it was
///   in, including every random stream and clock, so stepping on from a restored state gives
///   what stepping on from the original would have. Snapshots are immutable and may be
///   restored any number of times, in any order; a snapshot may share memory with the live
///   state (copy-on-write) as long as later steps never change what it holds.
/// - Episodes end. Every episode ends (done) within a bounded number of steps; the solvers
///   also stop at an event even if the simulation would go on, and at SolverConfig::max_steps.
/// - After done, Step is not called again until Reset or Restore.
///
/// Solvers call Reset once and then return to that state with Restore, so Reset may be slow.
class Simulation {
 public:
  virtual ~Simulation() = default;

  /// The dimensions of one step's disturbance and their nominal distributions.
  virtual std::vector<Disturbance> Disturbances() const = 0;
  /// Names of the failure kinds that StepResult::event_kind indexes (at least one).
  virtual std::vector<std::string> EventKinds() const = 0;

  /// Starts an episode; `seed` drives whatever randomness the actions do not.
  virtual void Reset(std::uint64_t seed) = 0;
  /// Advances one step with the disturbance sampled, from its nominal distribution, from a
  /// generator seeded with `action_seed`.
  virtual StepResult Step(std::uint64_t action_seed) = 0;
  /// The distance to failure of the current state (as in StepResult::distance): above 0 until a
  /// failure and 0 at one (adaptive multilevel splitting's target level; it refuses a 0 without
  /// a failure). It may rise and fall; splitting scores a path by its smallest so far. The
  /// solvers ask only after Reset, for the start of the shaping potential.
  virtual double Distance() const = 0;

  /// An immutable snapshot of the whole state, random streams and clocks included, that
  /// Restore brings back exactly (the contract above).
  virtual std::shared_ptr<const SimState> Save() const = 0;
  /// `state` must come from Save() of this simulation (or of one built with the same parameters).
  virtual void Restore(const SimState& state) = 0;

  /// Optional: sampling under a proposal. A simulation that accepts proposals samples each
  /// disturbance dimension i from N(proposal.mean[i], proposal.stddev[i]^2) instead of the
  /// nominal, and reports both log-likelihoods. Needed by the cross-entropy method.
  virtual bool AcceptsProposal() const { return false; }
  /// The default throws std::logic_error.
  virtual StepResult StepUnder(std::uint64_t action_seed, const Proposal& proposal);
  /// Optional: the disturbance values sampled in the last step, one per dimension (empty if the
  /// simulation does not expose them; the cross-entropy method needs them). Valid until the
  /// next call of any other member.
  virtual std::span<const double> LastDisturbance() const { return {}; }
};

}  // namespace mldm::ast
