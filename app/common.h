// What the search commands share (stress, stress-compare, search): Ctrl-C handling, the system
// and solver set-up from the command line's options, and the progress line on stderr.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ast/solver.h"
#include "search/case.h"
#include "search/cluster.h"

namespace mldm {

// Set by SIGINT and SIGTERM while an InterruptGuard lives.
extern std::atomic<bool> g_interrupted;

// Catches SIGINT and SIGTERM for its lifetime: searches poll g_interrupted, stop, and still
// write what they found.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

// Which system: walk1d, or the robot on a scenario with a planner; and its configuration.
struct SystemArgs {
  std::string system;    // "walk1d" or "robot"; empty: robot, unless --system was given
  std::string scenario;  // robot
  std::string planner;   // robot: empty means the configuration's planner.kind
  std::string config;    // a configuration file (mldm-ast/config@1)
  std::vector<std::string> sets;  // key=value, after the file
};

// What a search runs on: the system's spec (as cases keep it) and the solver's configuration
// (defaults, then the file's and --set's ast.* keys).
struct Setup {
  search::SystemSpec spec;
  std::string label;  // "walk1d", or "cave, mldm"
  ast::SolverConfig solver;
};

// Reads the options; bad ones are sim::InputErrors naming the option or file and the value.
Setup MakeSetup(const SystemArgs& args);

// The solver `stress` runs when --solver is not given, by what the search-quality benchmark
// measured (docs/AST.md, "Which solver when"): the cross-entropy method on walk1d, whose most
// likely failure is a steady push; MCTS on the robot; a plugin's system, the one its plugin
// names (SystemKind::solver), else MCTS.
std::string DefaultStressSolver(const std::string& kind);

std::string FormatLl(double ll);  // "%.2f"
using search::KindCounts;  // "stuck 3, collision 1" (search/cluster.h)
using search::TotalCount;

// A progress line on stderr: on a terminal one line rewritten in place (Due every 0.2 s),
// otherwise plain lines (Due every `plain_s`).
class StatusLine {
 public:
  explicit StatusLine(double plain_s = 10.0);
  bool tty() const { return tty_; }
  // Whether a line is due now (and if so, starts the next interval).
  bool Due();
  // Prints `line`; `last` ends a terminal's line.
  void Print(const std::string& line, bool last) const;

 private:
  bool tty_;
  double interval_s_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace mldm
