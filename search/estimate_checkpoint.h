/// @file
/// An estimate's checkpoint (docs/FORMATS.md, "Estimate checkpoint"): what the estimate is over
/// (its systems, as case files keep them), its configuration, and the journal of every episode
/// or splitting run it has finished (ast/estimate.h, EstimateJournal). `mldm-ast estimate
/// --checkpoint FILE` writes it as it goes; `--resume FILE` continues it, and ends with the
/// estimate an uninterrupted run gives, bit for bit.
///
/// It is JSON Lines: a header line, then lines of at most kRecordsPerLine records each, every
/// record the estimator's own bytes, base64 in the line. Written atomically (a whole new file
/// renamed into place), so a kill at any moment leaves the last good checkpoint.
#pragma once

#include <string>
#include <vector>

#include "ast/estimate.h"
#include "search/system_factory.h"

namespace mldm::search {

inline constexpr const char* kEstimateCheckpointFormat = "mldm-ast/estimate-checkpoint@2";
inline constexpr std::size_t kRecordsPerLine = 1024;

struct EstimateCheckpoint {
  std::vector<SystemSpec> systems;  ///< one per layout
  std::string label;                ///< "cave, mldm", as the output names it
  std::vector<std::string> layouts; ///< the layouts' scenario names (empty: one system)
  ast::EstimateConfig config;            ///< threads are not kept: each session chooses its own
  bool exact = false;               ///< walk1d: compare with the exact probability
  bool complete = false;            ///< the estimate ran to its end (not interrupted)
  double elapsed_s = 0.0;           ///< wall-clock seconds of every session so far
  ast::EstimateJournal journal;
};

nlohmann::json EstimateConfigToJson(const ast::EstimateConfig& c);
/// Every field required; bad values are sim::InputErrors naming `file` and the field.
ast::EstimateConfig EstimateConfigFromJson(const nlohmann::json& doc, const std::string& file, const std::string& path);

void WriteEstimateCheckpoint(const std::string& path, const EstimateCheckpoint& c);  ///< atomic
/// Checks every field (the systems by reading what they describe); a record is checked when the
/// estimate decodes it. Bad content is a sim::InputError naming the file, the line and the field.
EstimateCheckpoint ReadEstimateCheckpoint(const std::string& path);

}  // namespace mldm::search
