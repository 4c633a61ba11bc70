/// @file
/// Running a campaign: this process's trees in parallel on TBB (an MPI rank's share of them,
/// app/search.cpp), with a progress report, checkpoints on an interval and at the end (the
/// case files of the clusters first), Ctrl-C, and resume from a checkpoint.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "search/campaign.h"
#include "search/checkpoint.h"

namespace mldm::search {

class SystemFactory;

/// The case of a cluster's representative, as `stress` would write it.
Case ClusterCase(System& system, const CampaignSpec& spec, const Cluster& cluster);

/// A progress report's figures, every tree this session and before included.
struct CampaignStatus {
  double elapsed_s = 0.0;
  double remaining_s = -1.0;  ///< estimate; < 0: unknown
  std::int64_t iterations = 0, sim_steps = 0;
  double iterations_per_s = 0.0, sim_steps_per_s = 0.0;  ///< this session
  std::map<std::string, std::int64_t> failures_by_kind;
  bool has_best = false;
  double best_log_likelihood = 0.0;
  std::int64_t trees_done = 0, trees_total = -1, trees_running = 0;
  std::size_t clusters = 0;     ///< among the completed trees
  std::size_t cases_written = 0;
};

struct RunOptions {
  std::string out;   ///< the campaign directory
  int threads = 0;   ///< 0: all cores
  double checkpoint_s = 60.0;
  double progress_s = 0.2;  ///< how often `progress` is called
  int rank = 0, ranks = 1;  ///< MPI
  /// Whether checkpoints also write the case files of the clusters so far, in
  /// CasesFolder(rank, ranks).
  bool write_cases = true;
  /// Polled by the coordinating thread: true stops the campaign (SIGINT, SIGTERM).
  std::function<bool()> interrupted;
  /// Called from the coordinating thread every progress_s, and once at the end (last = true).
  std::function<void(const CampaignStatus&, bool last)> progress;
  /// For tests: once this many trees have completed in this session, stop as if interrupted.
  std::int64_t stop_after_trees = 0;
};

struct RunOutcome {
  Checkpoint checkpoint;            ///< as last written: the completed trees
  std::vector<TreeResult> partial;  ///< trees stopped early by an interruption
  bool interrupted = false;
  double session_s = 0.0;           ///< this session's wall-clock time running trees (not writing)
  CampaignStatus status;            ///< the last progress report's figures
  std::vector<std::string> not_written;  ///< representatives whose replay differed (not written)
};

/// Runs (or, given a checkpoint, resumes) a campaign: this rank's trees not yet done, in
/// parallel, checkpointing to RunOptions::out every checkpoint_s and at the end. Case files of
/// the clusters are written before the checkpoint that lists them.
RunOutcome RunCampaign(const CampaignSpec& spec, const RunOptions& options, const Checkpoint* resume = nullptr);

/// Writes the case file of every cluster whose representative differs from the one `cases`
/// says was written (updating `cases`), in parallel over `threads`, on systems of `factory` (of
/// spec.system; null: one of its own); returns the failures whose replay did not give the trace
/// back (not written).
std::vector<std::string> WriteClusterCases(const CampaignSpec& spec, const Clusters& clusters, const std::string& dir,
                                           std::map<ClusterKey, WrittenCase>& cases, int threads, int rank = 0,
                                           int ranks = 1, const SystemFactory* factory = nullptr);

}  // namespace mldm::search
