#include "search/cluster.h"

#include <algorithm>
#include <cmath>

#include "search/case.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

bool Before(double ll_a, std::int64_t tree_a, std::int64_t ord_a, double ll_b, std::int64_t tree_b, std::int64_t ord_b) {
  if (ll_a != ll_b) return ll_a > ll_b;
  if (tree_a != tree_b) return tree_a < tree_b;
  return ord_a < ord_b;
}

std::int64_t CellIndex(double v, double cell) {
  const double c = std::floor(v / cell);
  // Places are finite and within kilometres; clamp anyway so that a wild value cannot overflow.
  return static_cast<std::int64_t>(std::clamp(c, -1e15, 1e15));
}

}  // namespace

bool MoreLikely(const Failure& a, const Failure& b) {
  return Before(a.trace.log_likelihood, a.tree, a.ordinal, b.trace.log_likelihood, b.tree, b.ordinal);
}

ClusterKey KeyOf(const Failure& f, double cell) {
  return {f.kind, CellIndex(f.x, cell), CellIndex(f.y, cell), f.state};
}

std::string KeyName(const ClusterKey& key) {
  // m for minus; -INT64_MIN is not an int64, so the magnitude is taken unsigned.
  auto num = [](std::int64_t v) {
    const std::uint64_t magnitude = v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
    return (v < 0 ? std::string("m") : std::string()) + std::to_string(magnitude);
  };
  std::string name = key.kind;
  name.append("-x").append(num(key.cell_x)).append("-y").append(num(key.cell_y));
  if (!key.state.empty()) name.append("-").append(key.state);
  return sim::FileSafe(std::move(name));
}

Clusters::Clusters(double cell) : cell_(cell) {}

bool Clusters::WouldKeep(const ClusterKey& key, double log_likelihood, std::int64_t tree, std::int64_t ordinal) const {
  const auto it = clusters_.find(key);
  if (it == clusters_.end()) return true;
  const Failure& b = it->second.best;
  return Before(log_likelihood, tree, ordinal, b.trace.log_likelihood, b.tree, b.ordinal);
}

void Clusters::Add(const Failure& f) {
  const ClusterKey key = KeyOf(f, cell_);
  auto [it, fresh] = clusters_.try_emplace(key);
  Cluster& c = it->second;
  if (fresh) {
    c.key = key;
    c.best = f;
  } else if (MoreLikely(f, c.best)) {
    c.best = f;
  }
  ++c.count;
}

void Clusters::Count(const ClusterKey& key) {
  const auto it = clusters_.find(key);
  if (it == clusters_.end()) throw std::logic_error("Clusters::Count: a new cluster needs its failure");
  ++it->second.count;
}

void Clusters::AddCluster(const Cluster& theirs) {
  auto [it, fresh] = clusters_.try_emplace(theirs.key, theirs);
  if (fresh) return;
  Cluster& mine = it->second;
  mine.count += theirs.count;
  if (MoreLikely(theirs.best, mine.best)) mine.best = theirs.best;
}

void Clusters::Merge(const Clusters& other) {
  if (other.cell_ != cell_) throw std::logic_error("Clusters::Merge: different cell sizes");
  for (const auto& [key, theirs] : other.clusters_) AddCluster(theirs);
}

std::int64_t Clusters::failures() const {
  std::int64_t n = 0;
  for (const auto& [key, c] : clusters_) n += c.count;
  return n;
}

std::vector<const Cluster*> Clusters::Ranked() const {
  std::vector<const Cluster*> out;
  for (const auto& [key, c] : clusters_) out.push_back(&c);
  std::sort(out.begin(), out.end(), [](const Cluster* a, const Cluster* b) { return MoreLikely(a->best, b->best); });
  return out;
}

nlohmann::json ClustersToJson(const Clusters& clusters) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [key, c] : clusters.map()) {
    const Failure& b = c.best;
    list.push_back({{"kind", key.kind},
                    {"cell", {key.cell_x, key.cell_y}},
                    {"state", key.state},
                    {"count", c.count},
                    {"best",
                     {{"tree", b.tree}, {"ordinal", b.ordinal}, {"x", b.x}, {"y", b.y}, {"time_s", b.time_s},
                      {"trace", ast::TraceToJson(b.trace)}}}});
  }
  return {{"cell", clusters.cell()}, {"clusters", list}};
}

Clusters ClustersFromJson(const nlohmann::json& doc, const std::string& file) {
  const sim::JsonNode root(doc, file);
  root.RequireObject();
  root.AllowOnly({"cell", "clusters"});
  Clusters out(root.At("cell").Positive());
  const sim::JsonNode list = root.At("clusters");
  const std::size_t n = list.Size();
  for (std::size_t i = 0; i < n; ++i) {
    const sim::JsonNode c = list.Index(i);
    c.AllowOnly({"kind", "cell", "state", "count", "best"});
    const sim::JsonNode best = c.At("best");
    best.AllowOnly({"tree", "ordinal", "x", "y", "time_s", "trace"});
    Failure f;
    f.kind = c.At("kind").String();
    f.state = c.At("state").String();
    f.tree = best.At("tree").Integer(0, INT64_MAX);
    f.ordinal = best.At("ordinal").Integer(0, INT64_MAX);
    f.x = best.At("x").Number();
    f.y = best.At("y").Number();
    f.time_s = best.At("time_s").Number();
    f.trace = ast::TraceFromJson(best.At("trace"));
    if (!f.trace.event) best.At("trace").At("event").Fail("expected the failure's kind");
    if (f.trace.event_kind != f.kind) best.At("trace").At("event").Fail("differs from the cluster's kind");
    const ClusterKey key = KeyOf(f, out.cell());
    const sim::JsonNode cell = c.At("cell");
    if (cell.Size() != 2 || cell.Index(0).Integer(INT64_MIN, INT64_MAX) != key.cell_x ||
        cell.Index(1).Integer(INT64_MIN, INT64_MAX) != key.cell_y)
      cell.Fail("is not the cell of the representative's place");
    if (out.map().count(key)) c.Fail("a second cluster with the same key");
    const std::int64_t count = c.At("count").Integer(1, INT64_MAX);
    out.AddCluster({key, count, std::move(f)});
  }
  return out;
}

std::string KindCounts(const std::map<std::string, std::int64_t>& by_kind) {
  std::string out;
  for (const auto& [kind, n] : by_kind) out += (out.empty() ? "" : ", ") + kind + " " + std::to_string(n);
  return out;
}

std::int64_t TotalCount(const std::map<std::string, std::int64_t>& by_kind) {
  std::int64_t n = 0;
  for (const auto& [kind, count] : by_kind) n += count;
  return n;
}

}  // namespace mldm::search
