// `mldm-ast stress`, `replay`, the case half of `render`, and `stress-compare`: searching a
// system (the robot, or walk1d) for failures, keeping them as case files, checking that a case
// still reproduces, drawing it, and comparing the solvers' progress.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/common.h"
#include "search/case.h"
#include "sim/render.h"

namespace mldm {

struct StressArgs : SystemArgs {
  std::string solver;  // empty: the system's default (DefaultStressSolver)
  // Budget: when any of these is given (> 0) the budget is exactly those given; otherwise the
  // configuration's ast.budget.* (1000 iterations by default).
  std::int64_t iterations = 0;
  double seconds = 0.0;
  std::int64_t steps = 0;
  std::uint64_t seed = 1;        // the solver's
  std::uint64_t reset_seed = 1;  // the system's (Simulation::Reset)
  std::string out;               // directory
  bool json = false;
};

int Stress(const StressArgs& args);

// The system the command line names (its configuration loaded and checked), as case files keep
// it; `label` gets e.g. "cave, mldm" or "walk1d". Solver keys (ast.*) are accepted and ignored.
search::SystemSpec SystemSpecOf(const SystemArgs& args, std::string* label = nullptr);

// Exit 0 when the case reproduces, 1 when it does not (with what differs), 2 on a bad case.
int ReplayCaseCommand(const std::string& path, bool json);

// True when `path` holds a case file (a JSON object whose format is mldm-ast/case@1).
bool LooksLikeCase(const std::string& path);
// Draws a case: a robot case as an episode (sim::Render, replayed with recording on), a walk1d
// case as its walk against the step with the threshold lines.
int RenderCase(const std::string& path, const std::string& out, sim::RenderOptions options);

struct CompareArgs : SystemArgs {
  std::vector<std::string> solvers{"mcts", "random", "cem"};
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::int64_t steps = 100000;  // simulator-step budget of every search
  std::uint64_t reset_seed = 1;
  std::string out;    // the chart (.png or .svg)
  std::string table;  // optional: the Markdown table
  bool json = false;
};

int StressCompare(const CompareArgs& args);

}  // namespace mldm
