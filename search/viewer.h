/// @file
/// The episode viewer (docs/USAGE.md, "Watching a failure"): a self-contained HTML page (inline
/// SVG, CSS and JavaScript, no network) that plays a robot case back: the world, the true and
/// estimated poses with their trails, the coverage so far, the global IRM and the chosen
/// policy's path at each planning cycle, Algorithm 1's terms for both policies with the decision's
/// reason, the disturbances on a timeline, and the failure. `view CASE --out case.html` writes one;
/// `search` writes report.html, its cluster table with a viewer of each cluster's case.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "search/case.h"

namespace mldm::search {

/// Replays a robot case (InputError naming `file` for another system) with recording and returns
/// what the viewer draws: world geometry, terrain, samples, first-covered time per coverage cell,
/// decisions with the IRM of each cycle, the disturbances of each step and the failure.
nlohmann::json EpisodeViewData(const Case& c, const std::string& file);

/// One row of a report's cluster table, and the episode its viewer plays.
struct ViewerEntry {
  nlohmann::json row;      ///< shown as the table's columns, in order: {"cluster": ..., "kind": ..., ...}
  nlohmann::json episode;  ///< EpisodeViewData
};

/// The page: a table of the entries (sortable by any column, filtered by kind) when there are
/// several, and the viewer, which plays the selected entry's episode. Written atomically.
/// `columns` orders the table's columns (default: the rows' keys).
std::string ViewerPage(const std::string& title, const std::vector<ViewerEntry>& entries, const std::vector<std::string>& columns = {});
void WriteViewerPage(const std::string& path, const std::string& title, const std::vector<ViewerEntry>& entries,
                     const std::vector<std::string>& columns = {});

}  // namespace mldm::search
