// A Trace is one episode as the solvers found it: the seed actions that replay it and what
// they produced. TopTraces keeps the k most likely distinct failures of a search.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/simulation.h"

namespace mldm::ast {

struct Trace {
  std::uint64_t reset_seed = 0;          // Simulation::Reset
  std::vector<std::uint64_t> actions;    // one seed per step
  // The proposal each step sampled under, one per step; empty when every step was nominal.
  std::vector<Proposal> proposals;
  std::vector<double> log_likelihoods;   // nominal log p(x_t) per step
  double log_likelihood = 0.0;           // their sum, in step order
  bool event = false;                    // the episode ended in a failure, at its last step
  std::string event_kind;                // its name (Simulation::EventKinds), when event
  double distance = 0.0;                 // distance to failure at the end (0 at a failure)

  // The step (1-based) at which the failure happened: the episode stops there.
  std::size_t EventStep() const { return event ? actions.size() : 0; }
  bool operator==(const Trace&) const = default;
};

// Sums per-step log-likelihoods in step order, the one order every total is computed in, so
// that a total is bit-for-bit the same wherever it is computed.
double TotalLogLikelihood(const std::vector<double>& log_likelihoods);

// The k failures of highest total log-likelihood with distinct actions (and proposals), best
// first; ties keep the one found first.
class TopTraces {
 public:
  explicit TopTraces(int k) : k_(k) {}
  // Whether a trace of this total would be kept (if its actions are new): lets a solver skip
  // building traces that would be thrown away.
  bool Admits(double log_likelihood) const;
  // Keeps `trace` if it ranks among the k best and is not already kept; says whether it did.
  bool Insert(Trace trace);
  const std::vector<Trace>& traces() const { return traces_; }

 private:
  int k_;
  std::vector<Trace> traces_;
};

// Runs `trace` again on `sim` from Reset(trace.reset_seed), stepping as the trace says (under
// its proposals, if any) until its actions run out, the episode ends or an event happens, and
// returns what the simulation did: equal to `trace` when both are deterministic and exact.
Trace Replay(Simulation& sim, const Trace& trace);

// {"reset_seed", "actions", "log_likelihoods", "log_likelihood", "event", "event_kind",
//  "event_step", "distance"} and, when present, "proposals": [{"mean", "stddev"}, ...].
nlohmann::json ToJson(const Trace& trace);

}  // namespace mldm::ast
