/// @file
/// A campaign's files (docs/FORMATS.md): the checkpoint (the campaign's spec, its completed
/// trees merged, the cases written, the time spent) and the names of everything in a campaign
/// directory. A checkpoint is written atomically, after the case files it lists.
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "search/campaign.h"

namespace mldm::search {

inline constexpr const char* kCheckpointFormat = "mldm-ast/search-checkpoint@1";

/// The case file written for a cluster, and which failure it holds (its tree and ordinal).
struct WrittenCase {
  std::string file;  ///< relative to the campaign directory: cases/NAME.json (CaseFileName)
  std::int64_t tree = -1, ordinal = -1;
  bool Holds(const Failure& f) const { return f.tree == tree && f.ordinal == ordinal; }
};

/// A checkpoint: the campaign, the completed trees merged, the cases written, and the time
/// spent so far (docs/FORMATS.md).
struct Checkpoint {
  CampaignSpec spec;
  CampaignState state;
  std::map<ClusterKey, WrittenCase> cases;
  double elapsed_s = 0.0;  ///< wall-clock seconds of every session so far
  bool complete = false;   ///< every tree done (an hours campaign: its time was up)
  int rank = 0, ranks = 1; ///< MPI: whose trees these are (tree i belongs to rank i mod ranks)
};

nlohmann::json CampaignSpecToJson(const CampaignSpec& spec);
CampaignSpec CampaignSpecFromJson(const nlohmann::json& doc, const std::string& file);
nlohmann::json TreeSummaryToJson(const TreeSummary& t);
/// A tree's summary and clusters (how MPI ranks send trees stopped early to rank 0).
nlohmann::json TreeResultToJson(const TreeResult& t);
TreeResult TreeResultFromJson(const nlohmann::json& doc, const std::string& file);
nlohmann::json CheckpointToJson(const Checkpoint& c);
Checkpoint CheckpointFromJson(const nlohmann::json& doc, const std::string& file);
void WriteCheckpoint(const std::string& path, const Checkpoint& c);  ///< atomic
Checkpoint ReadCheckpoint(const std::string& path);

/// The file names inside a campaign directory.
std::string CheckpointPath(const std::string& dir, int rank = 0, int ranks = 1);
/// A campaign's cases are in cases/; under MPI each rank also writes the cases of its own
/// clusters, as it finds them, in cases-rank-R-of-N/ (rank 0 writes the merged cases/ at the end).
std::string CasesFolder(int rank = 0, int ranks = 1);
std::string CaseFileName(const ClusterKey& key, int rank = 0, int ranks = 1);  ///< CasesFolder/NAME.json
std::string PictureFileName(const ClusterKey& key);  ///< pictures/NAME.png

}  // namespace mldm::search
