/// @file
/// Case files (`mldm-ast/case@1`, docs/FORMATS.md): one failure found by a search, kept with
/// everything that rebuilds the system and replays it (the system, its scenario and
/// configuration, the reset seed and the action seeds), what it did (the outcome and the
/// trajectory's fingerprint), and which search found it. Replaying a case checks that the
/// system still does exactly that.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/trace.h"
#include "ast/walk1d.h"
#include "search/system.h"
#include "search/system_factory.h"

namespace mldm::search {

inline constexpr const char* kCaseFormat = "mldm-ast/case@1";
/// The most actions a case may hold (docs/RELIABILITY.md, "Limits"): a replay steps once per
/// action, and a million robot steps take about half an hour.
inline constexpr std::size_t kMaxCaseActions = 1'000'000;

struct Case {
  SystemSpec system;
  /// Which search found it: the solver, its seed, the failure's rank among those it kept (1:
  /// the most likely) and its parameters (the ast.* keys, nested without the "ast." prefix).
  std::string solver = "mcts";
  std::uint64_t solver_seed = 1;
  int rank = 1;
  nlohmann::json solver_parameters = nlohmann::json::object();
  /// What replays it and what it did: reset_seed, actions, proposals (empty: every step nominal),
  /// log_likelihoods per step, their total, event (true), event_kind and the final distance.
  ast::Trace trace;
  EventInfo event;  ///< kind, time and place of the failure, in the system's terms
  std::uint64_t fingerprint = 0;
  /// A case of the regression suite (search/regression.h) says what its replay must give:
  /// "failure" (it reproduces exactly) or "pass" (it no longer fails); empty for other cases.
  std::string expect;
};

/// The case's JSON document (seeds as decimal strings: JSON numbers lose precision above 2^53).
nlohmann::json CaseToJson(const Case& c);
/// Atomic (sim::WriteFileAtomic).
void WriteCase(const std::string& path, const Case& c);
/// Validates everything (format, fields, types, ranges, seeds, lengths, the totals, the
/// scenario, the configuration and the solver parameters): a bad document is a sim::InputError
/// naming `file`, the field and the value.
Case ParseCase(const nlohmann::json& doc, const std::string& file);
Case ReadCase(const std::string& path);

/// The system of a case, checked against the case: its event kind must be one of the system's
/// and its proposals must have one value per disturbance dimension (sim::InputError otherwise).
std::unique_ptr<System> MakeCaseSystem(const Case& c, const std::string& file);

/// What a replay did and how it differs from what the case recorded.
struct ReplayReport {
  ast::Trace trace;  ///< what the replay did
  EventInfo event;
  std::uint64_t fingerprint = 0;
  /// One line per difference, "field: expected X, got Y"; empty when the case reproduced.
  std::vector<std::string> differences;
  /// How many of them are of the log-likelihoods (each step's, the total) alone.
  std::size_t likelihood_differences = 0;
  bool Reproduced() const { return differences.empty(); }
  /// The replay did what the case recorded, step for step (the event, its step, time and place,
  /// the final distance and the fingerprint), with only the log-likelihoods that score it
  /// changed: after a change of how a system ranks its disturbances (StepResult::log_likelihood)
  /// such a case is the same failure and can be rescored (RescoredCase).
  bool OnlyLikelihoodsDiffer() const { return !differences.empty() && differences.size() == likelihood_differences; }
};

/// Replays the case's actions on `system` (from Reset(reset_seed)) and compares the outcome
/// (event kind, step, time, place, each step's log-likelihood, the total, the distance) and the
/// fingerprint with the case's, exactly.
ReplayReport ReplayCase(System& system, const Case& c);

/// The case with the replay's log-likelihoods (each step's and their total).
Case RescoredCase(Case c, const ReplayReport& r);

/// The case of a failure a search found: replays `trace` on `system` for the event's time and
/// place and the fingerprint. Throws std::runtime_error when the replay does not give the
/// trace back (a system that is not deterministic).
Case CaseFromTrace(System& system, const SystemSpec& spec, const ast::Trace& trace);

/// Seeds as every file writes them (ast/trace.h): decimal strings.
using ast::ParseSeedText;
using ast::SeedText;

}  // namespace mldm::search
