/// @file
/// A Trace is one episode as the solvers found it: the seed actions that replay it and what
/// they produced. TopTraces keeps the k most likely distinct failures of a search.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/simulation.h"
#include "sim/input.h"

namespace mldm::ast {

/// One episode: its Reset seed, its seed actions (and proposals) and what they produced.
struct Trace {
  std::uint64_t reset_seed = 0;          ///< Simulation::Reset
  std::vector<std::uint64_t> actions;    ///< one seed per step
  /// The proposal each step sampled under, one per step; empty when every step was nominal.
  std::vector<Proposal> proposals;
  std::vector<double> log_likelihoods;   ///< nominal log p(x_t) per step
  double log_likelihood = 0.0;           ///< their sum, in step order
  bool event = false;                    ///< the episode ended in a failure, at its last step
  std::string event_kind;                ///< its name (Simulation::EventKinds), when event
  double distance = 0.0;                 ///< distance to failure at the end (0 at a failure)

  /// The step (1-based) at which the failure happened: the episode stops there.
  std::size_t EventStep() const { return event ? actions.size() : 0; }
  /// Equal in every field, bit for bit (what Replay of a deterministic system gives).
  bool operator==(const Trace&) const = default;
};

/// Sums per-step log-likelihoods in step order, the one order every total is computed in, so
/// that a total is bit-for-bit the same wherever it is computed.
double TotalLogLikelihood(const std::vector<double>& log_likelihoods);

/// The k failures of highest total log-likelihood with distinct actions (and proposals), best
/// first; ties keep the one found first.
class TopTraces {
 public:
  /// Keeps at most `k` traces.
  explicit TopTraces(int k) : k_(k) {}
  /// Whether a trace of this total would be kept (if its actions are new): lets a solver skip
  /// building traces that would be thrown away.
  bool Admits(double log_likelihood) const;
  /// Keeps `trace` if it ranks among the k best and is not already kept; says whether it did.
  bool Insert(Trace trace);
  /// The traces kept, best first.
  const std::vector<Trace>& traces() const { return traces_; }

 private:
  int k_;
  std::vector<Trace> traces_;
};

/// Runs `trace` again on `sim` from Reset(trace.reset_seed), stepping as the trace says (under
/// its proposals, if any) until its actions run out, the episode ends or an event happens, and
/// returns what the simulation did: equal to `trace` when both are deterministic and exact.
Trace Replay(Simulation& sim, const Trace& trace);

// ---------------------------------------------------------------------------------------------
// The trace codec: every JSON form of a trace (campaign checkpoints and rank results, a solver
// result's failures, the fields of a case file) is written and read by these functions.

///@{
/// Seeds as JSON keeps them: decimal strings (JSON numbers lose precision above 2^53). Read back
/// from decimal or 0x-prefixed hex strings; anything else is a sim::InputError naming `file`,
/// `field` and the text.
std::string SeedText(std::uint64_t seed);
std::uint64_t ParseSeedText(const std::string& text, const std::string& file, const std::string& field);
///@}

///@{
/// ["1234", ...]; and back: a non-empty list of seed strings.
nlohmann::json SeedsToJson(const std::vector<std::uint64_t>& seeds);
std::vector<std::uint64_t> SeedsFromJson(const sim::JsonNode& list);
///@}
///@{
/// [{"mean": [...], "stddev": [...]}, ...]; and back: one per step, every one of one non-empty
/// size, stddevs positive.
nlohmann::json ProposalsToJson(const std::vector<Proposal>& proposals);
std::vector<Proposal> ProposalsFromJson(const sim::JsonNode& list, std::size_t steps);
///@}
/// One log-likelihood per step, and their total, which must be their sum in step order
/// (TotalLogLikelihood) bit for bit.
std::vector<double> LogLikelihoodsFromJson(const sim::JsonNode& list, const sim::JsonNode& total, std::size_t steps);

/// {"reset_seed", "actions", "log_likelihoods", "log_likelihood", "event" (the failure's kind,
/// "" for none), "distance"} and, when the trace has them, "proposals".
nlohmann::json TraceToJson(const Trace& trace);
/// What TraceToJson wrote: every field checked, a sim::InputError naming the node's file and
/// the field otherwise.
Trace TraceFromJson(const sim::JsonNode& node);

}  // namespace mldm::ast
