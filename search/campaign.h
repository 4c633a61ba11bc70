/// @file
/// Campaigns (docs/SEARCH.md): many independent solver runs ("trees") on one system, each with
/// its own seed split from a master seed and a fixed iteration budget, their failures
/// clustered (search/cluster.h) and merged in an order that does not depend on the threads.
/// This file holds what a campaign is (its spec), one tree, and the merged state of a set of
/// trees; search/checkpoint.h keeps them in files, search/campaign_runner.h runs them in
/// parallel (and, with app/search.cpp, across MPI processes).
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/solver.h"
#include "search/case.h"
#include "search/cluster.h"

namespace mldm::search {

/// What a campaign's results are a function of (a checkpoint keeps it all).
struct CampaignSpec {
  SystemSpec system;
  std::string label = "walk1d";  ///< for progress lines and the report: "walk1d", "cave, mldm"
  std::string solver = "mcts";   ///< mcts, random or cem
  /// The solver's parameters (the ast.* keys). Its budget, seed, reset_seed, top_k and monitor
  /// are the campaign's business: each tree gets its own.
  ast::SolverConfig solver_config;
  std::uint64_t seed = 1;        ///< the master seed
  std::uint64_t reset_seed = 1;  ///< Simulation::Reset of every tree: the system's own noise
  std::int64_t tree_iterations = 100;  ///< each tree's budget
  /// The campaign's budget: exactly one of these is > 0. `iterations` makes
  /// ceil(iterations / tree_iterations) trees, the last one with what is left; `hours` starts
  /// full trees until that much wall-clock time has gone (the trees running then finish).
  std::int64_t iterations = 0;
  double hours = 0.0;
  double cell = 5.0;  ///< the clusters' grid cell, in the units of the place (metres; walk1d: x)

  /// Throws sim::InputError naming the first bad field.
  void Validate() const;
};

/// The solver seed of tree `tree`: Mix64(SplitSeed(master, "search.tree") + tree).
std::uint64_t TreeSeed(std::uint64_t master, std::int64_t tree);
/// How many trees a campaign with an iteration budget has (-1 with an hours budget).
std::int64_t TreeCount(const CampaignSpec& spec);
/// Tree `tree`'s iteration budget.
std::int64_t TreeIterations(const CampaignSpec& spec, std::int64_t tree);
/// The ast.* keys' values, nested without the "ast." prefix (as a case's found_by.parameters).
nlohmann::json SolverParametersJson(const ast::SolverConfig& config);

struct TreeSummary {
  std::int64_t index = 0;
  std::uint64_t seed = 0;
  std::int64_t iterations = 0;
  std::int64_t sim_steps = 0;
  std::int64_t replay_steps = 0;
  std::map<std::string, std::int64_t> failures_by_kind;
  double best_log_likelihood = 0.0;  ///< of its failures; meaningless when it has none
  bool complete = false;             ///< it spent its whole budget
  double wall_seconds = 0.0;         ///< the only field that is not repeatable
  std::int64_t Failures() const;
};

struct TreeResult {
  TreeSummary summary;
  Clusters clusters;
};

/// What a running tree publishes for progress reports (relaxed atomics, read by another thread).
struct LiveTree {
  std::atomic<std::int64_t> iterations{0}, sim_steps{0};
  std::vector<std::atomic<std::int64_t>> failures;  ///< by event kind index
  std::atomic<double> best{-INFINITY};
  explicit LiveTree(std::size_t kinds) : failures(kinds) {}
  void Clear();
};

/// Runs tree `tree` of the campaign on `system` (which it resets): a pure function of the spec
/// and the index, unless `stop` (polled between iterations) ends it early, which leaves it
/// incomplete. `live`, if given, is updated as it goes. The tree may hold `snapshot_share` of
/// the MCTS memory cap ast.mcts.max_snapshot_mb (1 / the trees run at once; results do not depend on it).
TreeResult RunTree(const CampaignSpec& spec, System& system, std::int64_t tree, const std::atomic<bool>& stop,
                   LiveTree* live = nullptr, double snapshot_share = 1.0);

/// The merged result of a set of completed trees: a function of that set alone.
struct CampaignState {
  std::map<std::int64_t, TreeSummary> trees;
  Clusters clusters;
  explicit CampaignState(double cell = 1.0) : clusters(cell) {}
  void Add(const TreeResult& tree);
  /// Adds another state's trees (which must be other trees).
  void Merge(const CampaignState& other);
  std::int64_t Iterations() const;
  std::int64_t SimSteps() const;
  std::int64_t ReplaySteps() const;
  std::map<std::string, std::int64_t> FailuresByKind() const;
};

}  // namespace mldm::search
