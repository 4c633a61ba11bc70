// `mldm-ast evaluate`: the paper's comparison. Runs every planner on every scenario (or on
// several generated layouts of each family) over several seeds, in parallel, and writes a table
// of coverage rate and final coverage (means with 95% Student-t intervals, over the layouts'
// means when there are several), switches per minute and freezes, the spread across and within
// layouts, the coverage-versus-time curves, and one chart per scenario.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planner/registry.h"

namespace mldm {

struct EvaluateArgs {
  std::vector<std::string> scenarios{"subway", "maze", "cave"};
  std::vector<std::string> planners = planner::PlannerKindNames();  // every registered kind
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  int layouts = 1;  // > 1: layouts 1..N (generator seeds) of each family named in `scenarios`
  double minutes = 20.0;
  double sample_s = 10.0;  // the coverage curve's step
  int threads = 0;         // 0: all cores
  std::string config;
  std::vector<std::string> sets;
  std::string out;         // directory
  bool json = false;
};

int Evaluate(const EvaluateArgs& args);

}  // namespace mldm
