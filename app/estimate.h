// `mldm-ast estimate` (one failure-probability estimate, or a repeated study of one) and
// `mldm-ast compare` (several configurations estimated with the same budget: table and chart).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/stress.h"

namespace mldm {

struct EstimateArgs : SystemArgs {
  std::string method = "mc";
  std::int64_t budget = 100000;  // simulator steps
  std::uint64_t seed = 1;
  // Unset: marginal over the system's own randomness (a reset seed per episode); set: given it.
  std::optional<std::uint64_t> reset_seed;
  // > 1: the estimate is over layouts of a generated family (--scenario FAMILY: 1..N;
  // FAMILY:S: S..S+N-1), each episode's drawn uniformly; --scenario FAMILY:A-B says the same.
  int layouts = 1;
  int threads = 0;
  int particles = 100;   // AMS
  int runs = 0;          // AMS: splitting runs (0: from a pilot, to the budget)
  int population = 200;  // IS: cross-entropy population
  int repeat = 0;        // > 0: that many estimates with seeds seed, seed + 1, ...: RMSE and coverage
  bool exact = false;    // walk1d: compare with the exact probability (density propagation)
  bool json = false;
  // An estimate checkpoint (search/estimate_checkpoint.h) to write as it goes, a new file; or
  // one to continue (then the estimate comes from it, and `given` must be empty).
  std::string checkpoint;
  std::string resume;
  double checkpoint_s = 60.0;      // seconds between checkpoints
  std::vector<std::string> given;  // the options given that define the estimate (for --resume)
};

int EstimateCommand(const EstimateArgs& args);

struct CompareConfigsArgs {
  std::vector<std::string> configs;  // files (mldm-ast/config@1) or key=value,key=value
  std::string system;                // "walk1d" or robot (default)
  std::string scenario;
  std::string planner;
  std::vector<std::string> sets;     // applied to every configuration, before its own
  std::string method = "mc";
  std::int64_t budget = 100000;
  std::uint64_t seed = 1;
  std::optional<std::uint64_t> reset_seed;
  int layouts = 1;
  int threads = 0;
  int particles = 100;
  int runs = 0;
  int population = 200;
  std::string out;    // chart (.png or .svg)
  std::string table;  // optional Markdown table
  bool json = false;
};

int CompareCommand(const CompareConfigsArgs& args);

}  // namespace mldm
