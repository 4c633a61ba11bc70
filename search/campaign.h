// Campaigns (docs/SEARCH.md): many independent solver runs ("trees") on one system, each with
// its own seed split from a master seed and a fixed iteration budget, run in parallel with TBB
// (and across processes with MPI, app/search.cpp), their failures clustered (search/cluster.h)
// and merged in an order that does not depend on the threads. A campaign checkpoints what it
// has done and resumes from there.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/solver.h"
#include "search/case.h"
#include "search/cluster.h"

namespace mldm::search {

inline constexpr const char* kCheckpointFormat = "mldm-ast/search-checkpoint@1";

// What a campaign's results are a function of (a checkpoint keeps it all).
struct CampaignSpec {
  SystemSpec system;
  std::string label = "walk1d";  // for progress lines and the report: "walk1d", "cave, mldm"
  std::string solver = "mcts";   // mcts, random or cem
  // The solver's parameters (the ast.* keys). Its budget, seed, reset_seed, top_k and monitor
  // are the campaign's business: each tree gets its own.
  ast::SolverConfig solver_config;
  std::uint64_t seed = 1;        // the master seed
  std::uint64_t reset_seed = 1;  // Simulation::Reset of every tree: the system's own noise
  std::int64_t tree_iterations = 100;  // each tree's budget
  // The campaign's budget: exactly one of these is > 0. `iterations` makes
  // ceil(iterations / tree_iterations) trees, the last one with what is left; `hours` starts
  // full trees until that much wall-clock time has gone (the trees running then finish).
  std::int64_t iterations = 0;
  double hours = 0.0;
  double cell = 5.0;  // the clusters' grid cell, in the units of the place (metres; walk1d: x)

  // Throws sim::InputError naming the first bad field.
  void Validate() const;
};

// The solver seed of tree `tree`: Mix64(SplitSeed(master, "search.tree") + tree).
std::uint64_t TreeSeed(std::uint64_t master, std::int64_t tree);
// How many trees a campaign with an iteration budget has (-1 with an hours budget).
std::int64_t TreeCount(const CampaignSpec& spec);
// Tree `tree`'s iteration budget.
std::int64_t TreeIterations(const CampaignSpec& spec, std::int64_t tree);
// The ast.* keys' values, nested without the "ast." prefix (as a case's found_by.parameters).
nlohmann::json SolverParametersJson(const ast::SolverConfig& config);

struct TreeSummary {
  std::int64_t index = 0;
  std::uint64_t seed = 0;
  std::int64_t iterations = 0;
  std::int64_t sim_steps = 0;
  std::int64_t replay_steps = 0;
  std::map<std::string, std::int64_t> failures_by_kind;
  double best_log_likelihood = 0.0;  // of its failures; meaningless when it has none
  bool complete = false;             // it spent its whole budget
  double wall_seconds = 0.0;         // the only field that is not repeatable
  std::int64_t Failures() const;
};

struct TreeResult {
  TreeSummary summary;
  Clusters clusters;
};

// What a running tree publishes for progress reports (relaxed atomics, read by another thread).
struct LiveTree {
  std::atomic<std::int64_t> iterations{0}, sim_steps{0};
  std::vector<std::atomic<std::int64_t>> failures;  // by event kind index
  std::atomic<double> best{-INFINITY};
  explicit LiveTree(std::size_t kinds) : failures(kinds) {}
  void Clear();
};

// Runs tree `tree` of the campaign on `system` (which it resets): a pure function of the spec
// and the index, unless `stop` (polled between iterations) ends it early, which leaves it
// incomplete. `live`, if given, is updated as it goes.
TreeResult RunTree(const CampaignSpec& spec, System& system, std::int64_t tree, const std::atomic<bool>& stop,
                   LiveTree* live = nullptr);

// The merged result of a set of completed trees: a function of that set alone.
struct CampaignState {
  std::map<std::int64_t, TreeSummary> trees;
  Clusters clusters;
  explicit CampaignState(double cell = 1.0) : clusters(cell) {}
  void Add(const TreeResult& tree);
  // Adds another state's trees (which must be other trees).
  void Merge(const CampaignState& other);
  std::int64_t Iterations() const;
  std::int64_t SimSteps() const;
  std::int64_t ReplaySteps() const;
  std::map<std::string, std::int64_t> FailuresByKind() const;
};

// The case file written for a cluster, and which failure it holds (its tree and ordinal).
struct WrittenCase {
  std::string file;  // relative to the campaign directory: cases/NAME.json (CaseFileName)
  std::int64_t tree = -1, ordinal = -1;
  bool Holds(const Failure& f) const { return f.tree == tree && f.ordinal == ordinal; }
};

// A checkpoint: the campaign, the completed trees merged, the cases written, and the time
// spent so far (docs/FORMATS.md).
struct Checkpoint {
  CampaignSpec spec;
  CampaignState state;
  std::map<ClusterKey, WrittenCase> cases;
  double elapsed_s = 0.0;  // wall-clock seconds of every session so far
  bool complete = false;   // every tree done (an hours campaign: its time was up)
  int rank = 0, ranks = 1; // MPI: whose trees these are (tree i belongs to rank i mod ranks)
};

nlohmann::json CampaignSpecToJson(const CampaignSpec& spec);
CampaignSpec CampaignSpecFromJson(const nlohmann::json& doc, const std::string& file);
nlohmann::json TreeSummaryToJson(const TreeSummary& t);
// A tree's summary and clusters (how MPI ranks send trees stopped early to rank 0).
nlohmann::json TreeResultToJson(const TreeResult& t);
TreeResult TreeResultFromJson(const nlohmann::json& doc, const std::string& file);
nlohmann::json CheckpointToJson(const Checkpoint& c);
Checkpoint CheckpointFromJson(const nlohmann::json& doc, const std::string& file);
void WriteCheckpoint(const std::string& path, const Checkpoint& c);  // atomic
Checkpoint ReadCheckpoint(const std::string& path);

// The file names inside a campaign directory.
std::string CheckpointPath(const std::string& dir, int rank = 0, int ranks = 1);
// A campaign's cases are in cases/; under MPI each rank also writes the cases of its own
// clusters, as it finds them, in cases-rank-R-of-N/ (rank 0 writes the merged cases/ at the end).
std::string CasesFolder(int rank = 0, int ranks = 1);
std::string CaseFileName(const ClusterKey& key, int rank = 0, int ranks = 1);  // CasesFolder/NAME.json
std::string PictureFileName(const ClusterKey& key);  // pictures/NAME.png

// The case of a cluster's representative, as `stress` would write it.
Case ClusterCase(System& system, const CampaignSpec& spec, const Cluster& cluster);

// A progress report's figures, every tree this session and before included.
struct CampaignStatus {
  double elapsed_s = 0.0;
  double remaining_s = -1.0;  // estimate; < 0: unknown
  std::int64_t iterations = 0, sim_steps = 0;
  double iterations_per_s = 0.0, sim_steps_per_s = 0.0;  // this session
  std::map<std::string, std::int64_t> failures_by_kind;
  bool has_best = false;
  double best_log_likelihood = 0.0;
  std::int64_t trees_done = 0, trees_total = -1, trees_running = 0;
  std::size_t clusters = 0;     // among the completed trees
  std::size_t cases_written = 0;
};

struct RunOptions {
  std::string out;   // the campaign directory
  int threads = 0;   // 0: all cores
  double checkpoint_s = 60.0;
  double progress_s = 0.2;  // how often `progress` is called
  int rank = 0, ranks = 1;  // MPI
  // Whether checkpoints also write the case files of the clusters so far, in
  // CasesFolder(rank, ranks).
  bool write_cases = true;
  // Polled by the coordinating thread: true stops the campaign (SIGINT, SIGTERM).
  std::function<bool()> interrupted;
  // Called from the coordinating thread every progress_s, and once at the end (last = true).
  std::function<void(const CampaignStatus&, bool last)> progress;
  // For tests: once this many trees have completed in this session, stop as if interrupted.
  std::int64_t stop_after_trees = 0;
};

struct RunOutcome {
  Checkpoint checkpoint;            // as last written: the completed trees
  std::vector<TreeResult> partial;  // trees stopped early by an interruption
  bool interrupted = false;
  double session_s = 0.0;           // this session's wall-clock time running trees (not writing)
  CampaignStatus status;            // the last progress report's figures
  std::vector<std::string> not_written;  // representatives whose replay differed (not written)
};

// Runs (or, given a checkpoint, resumes) a campaign: this rank's trees not yet done, in
// parallel, checkpointing to RunOptions::out every checkpoint_s and at the end. Case files of
// the clusters are written before the checkpoint that lists them.
RunOutcome RunCampaign(const CampaignSpec& spec, const RunOptions& options, const Checkpoint* resume = nullptr);

// Writes the case file of every cluster whose representative differs from the one `cases`
// says was written (updating `cases`), in parallel over `threads`; returns the failures whose
// replay did not give the trace back (not written).
std::vector<std::string> WriteClusterCases(const CampaignSpec& spec, const Clusters& clusters, const std::string& dir,
                                           std::map<ClusterKey, WrittenCase>& cases, int threads, int rank = 0,
                                           int ranks = 1);

}  // namespace mldm::search
