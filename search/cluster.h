/// @file
/// De-duplicating the failures of a campaign (docs/SEARCH.md): failures fall into the same
/// cluster when they have the same kind, happen in the same grid cell of the place and with the
/// system in the same state (search::System::FailureState). A cluster keeps how many failures
/// it holds and its most likely one, the representative that becomes its case file.
#pragma once

#include <compare>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/trace.h"

namespace mldm::search {

/// One failure as a campaign saw it: what it was, where, in which state, the trace that
/// replays it, and where it was found (the tree, and its place among that tree's failures).
struct Failure {
  std::string kind;     ///< the event kind
  double x = 0.0, y = 0.0;  ///< search::EventInfo's place: robot metres; walk1d x = the walk's value, y = 0
  double time_s = 0.0;  ///< search::EventInfo::time_s
  std::string state;    ///< System::FailureState() right after the failure's step
  ast::Trace trace;     ///< replays it; trace.log_likelihood ranks it
  std::int64_t tree = 0;     ///< the campaign tree that found it
  std::int64_t ordinal = 0;  ///< 0 for the tree's first failure, 1 for its second, ...
};

/// The order representatives are chosen by: the higher log-likelihood wins; a tie goes to the
/// lower tree index, then to the earlier failure within the tree. A total order that does not
/// depend on the order in which trees finish, so merging is the same whatever the threads do.
bool MoreLikely(const Failure& a, const Failure& b);

struct ClusterKey {
  std::string kind;
  std::int64_t cell_x = 0, cell_y = 0;  ///< floor(x / cell), floor(y / cell)
  std::string state;
  auto operator<=>(const ClusterKey&) const = default;
};

/// The key of a failure with grid cells of `cell` (in the units of Failure::x and y).
ClusterKey KeyOf(const Failure& f, double cell);
/// A file-name-safe name of the key: "stuck-x12-ym3-global" (m for minus).
std::string KeyName(const ClusterKey& key);

struct Cluster {
  ClusterKey key;
  std::int64_t count = 0;  ///< failures in it
  Failure best;            ///< its most likely failure (MoreLikely)
};

class Clusters {
 public:
  explicit Clusters(double cell = 1.0);

  double cell() const { return cell_; }
  /// Whether a failure of this key and log-likelihood would become its cluster's
  /// representative (lets a caller skip building a trace that would be thrown away); `tree`
  /// and `ordinal` break ties as MoreLikely does.
  bool WouldKeep(const ClusterKey& key, double log_likelihood, std::int64_t tree, std::int64_t ordinal) const;
  void Add(const Failure& f);
  /// Counts `key` once more without a representative (the failure would not be kept).
  void Count(const ClusterKey& key);
  /// Adds every cluster of `other` (same cell size): counts add up, the more likely
  /// representative stays. Commutative and associative.
  void Merge(const Clusters& other);
  /// Merges one cluster in (its key must be that of its representative with this cell size).
  void AddCluster(const Cluster& cluster);

  std::size_t size() const { return clusters_.size(); }
  std::int64_t failures() const;
  const std::map<ClusterKey, Cluster>& map() const { return clusters_; }
  /// Most likely first (MoreLikely of their representatives).
  std::vector<const Cluster*> Ranked() const;

 private:
  double cell_;
  std::map<ClusterKey, Cluster> clusters_;
};

/// {"cell", "clusters": [{"kind", "cell": [i, j], "state", "count", "best": {"tree", "ordinal",
/// "x", "y", "time_s", "trace": ast::TraceToJson}}, ...]}.
nlohmann::json ClustersToJson(const Clusters& clusters);
/// Reads what ClustersToJson wrote; a bad document is a sim::InputError naming `file` and the field.
Clusters ClustersFromJson(const nlohmann::json& doc, const std::string& file);

/// Failures counted by kind: "collision 1, stuck 3" (empty when there are none), and the total.
std::string KindCounts(const std::map<std::string, std::int64_t>& by_kind);
std::int64_t TotalCount(const std::map<std::string, std::int64_t>& by_kind);

}  // namespace mldm::search
