/// @file
/// A campaign's report (docs/FORMATS.md): DIR/report.md, a table of the clusters with a picture
/// of each representative's episode, and DIR/report.json, the same figures for programs.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "search/checkpoint.h"
#include "search/cluster.h"

namespace mldm::search {

inline constexpr const char* kReportFormat = "mldm-ast/search-report@1";

struct ReportInput {
  CampaignSpec spec;
  Clusters clusters;  ///< every tree's, the interrupted ones' too
  std::map<ClusterKey, WrittenCase> cases;
  std::int64_t trees = 0, partial_trees = 0;  ///< completed, and stopped early
  std::int64_t iterations = 0, sim_steps = 0, replay_steps = 0;
  std::map<std::string, std::int64_t> failures_by_kind;
  bool complete = false;  ///< every tree done
  int ranks = 1;          ///< MPI processes
  int threads = 1;        ///< per process
  /// Not repeatable: kept apart, under "timing".
  double elapsed_s = 0.0;  ///< every session's wall-clock time
  double session_s = 0.0;  ///< this session's
  std::int64_t session_iterations = 0, session_sim_steps = 0;
  int max_pictures = -1;   ///< draw the pictures of this many clusters, the most likely ones (-1: all)
};

/// The report input of a finished run (RunCampaign's outcome, or a merge of several ranks').
ReportInput MakeReportInput(const Checkpoint& checkpoint, const std::vector<TreeResult>& partial);

struct ReportFiles {
  std::string markdown, json;
  std::string html;  ///< report.html, robot campaigns with at least one cluster drawn
  std::vector<std::string> pictures;
  nlohmann::json doc;  ///< report.json's document
};

/// Draws the pictures (in parallel over `threads`) and writes report.md and report.json in
/// `dir`, and for a robot campaign report.html (the clusters' table and episode viewer,
/// search/viewer.h), all atomically.
ReportFiles WriteReport(const std::string& dir, const ReportInput& input, int threads);

/// The document of report.json: {"format", "campaign", "complete", "trees", "partial_trees",
/// "iterations", "sim_steps", "replay_steps", "failures", "failures_by_kind",
/// "best_log_likelihood", "clusters": [...], "timing": {...}}. Everything but "timing" is a
/// function of the campaign and the set of trees done.
nlohmann::json ReportJson(const ReportInput& input);

/// "x 60 to 65 m, y -15 to -10 m" (robot) or "x 10 to 11" (walk1d).
std::string PlaceText(const ClusterKey& key, double cell, const std::string& system);

}  // namespace mldm::search
