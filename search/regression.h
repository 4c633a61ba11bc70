/// @file
/// The regression suite (docs/REGRESSION.md): case files (mldm-ast/case@1) kept in a directory,
/// each with what its replay must give. A case expecting "failure" must still reproduce exactly
/// (the same event, step, time, place, log-likelihoods, distance and fingerprint); a case
/// expecting "pass" (a failure that a planner fix removed) must replay its actions without any
/// failure. This file holds the checks and the names; `mldm-ast regress` (app/regress.cpp) the
/// commands.
#pragma once

#include <string>
#include <vector>

#include "search/case.h"

namespace mldm::search {

inline constexpr const char* kDefaultRegressionDir = "results/regression";

/// What a case's expectation came to.
struct ExpectationCheck {
  std::string expect;  ///< "failure" or "pass", as the case says
  bool holds = false;
  /// What the replay did, in a few words: "reproduces", "no failure in 42 steps",
  /// "stuck at step 42, another trajectory", "collision at step 12".
  std::string now;
  /// One line: why the expectation holds or does not.
  std::string reason;
  ReplayReport replay;
};

/// Replays `c` on `system` (MakeCaseSystem(c, ...)) and checks its expectation, which must be set
/// (std::invalid_argument otherwise).
ExpectationCheck CheckExpectation(System& system, const Case& c);

/// The failure a case recorded, or the outcome of a replay, in a few words: "stuck at step 42
/// (t = 42 s, at 10.3, -4.1)", "crossing at step 10 (x = -10.28)", "no failure in 42 steps".
std::string RecordedOutcomeText(const Case& c);
std::string ReplayOutcomeText(const Case& c, const ReplayReport& r);

/// The suite's file name of a case, stable and readable:
/// `<scenario>-<planner>-<kind>-<fingerprint>.json` for the robot (the scenario as the command line
/// names it: `cave`, `maze_3` for maze:3, a hand-written world by its name),
/// `walk1d-<kind>-<fingerprint>.json` for walk1d. The fingerprint is the recorded one. (`regress
/// add` appends -2, -3, ... when a different case of the suite already has the name.)
std::string RegressionFileName(const Case& c);

/// Whether two cases replay the same inputs: the same system (kind, scenario, planner,
/// configuration), reset seed, actions and proposals. Such cases are duplicates whatever their
/// recorded outcome, search or expectation.
bool SameReplayInputs(const Case& a, const Case& b);

/// The suite's files: every *.json directly in `dir`, sorted by name. A missing directory, or a
/// path that is not one, is a sim::InputError.
std::vector<std::string> RegressionFiles(const std::string& dir);

}  // namespace mldm::search
