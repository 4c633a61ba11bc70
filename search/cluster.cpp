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
  auto num = [](std::int64_t v) { return v < 0 ? "m" + std::to_string(-v) : std::to_string(v); };
  std::string name = key.kind + "-x" + num(key.cell_x) + "-y" + num(key.cell_y);
  if (!key.state.empty()) name += "-" + key.state;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return name;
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

nlohmann::json TraceToJson(const ast::Trace& t) {
  std::vector<std::string> actions;
  actions.reserve(t.actions.size());
  for (std::uint64_t a : t.actions) actions.push_back(SeedText(a));
  nlohmann::json j = {{"reset_seed", SeedText(t.reset_seed)}, {"actions", actions},
                      {"log_likelihoods", t.log_likelihoods}, {"log_likelihood", t.log_likelihood},
                      {"event", t.event_kind}, {"distance", t.distance}};
  if (!t.proposals.empty()) {
    nlohmann::json& ps = j["proposals"] = nlohmann::json::array();
    for (const auto& p : t.proposals) ps.push_back({{"mean", p.mean}, {"stddev", p.stddev}});
  }
  return j;
}

ast::Trace TraceFromJson(const nlohmann::json& doc, const std::string& file, const std::string& field) {
  const sim::JsonNode root(doc, file, field);
  root.RequireObject();
  root.AllowOnly({"reset_seed", "actions", "log_likelihoods", "log_likelihood", "event", "distance", "proposals"});
  ast::Trace t;
  t.reset_seed = ParseSeedText(root.At("reset_seed").String(), file, field + ".reset_seed");
  const sim::JsonNode actions = root.At("actions");
  const std::size_t steps = actions.Size();
  if (steps == 0) actions.Fail("a failure has at least one action");
  for (std::size_t i = 0; i < steps; ++i) {
    const sim::JsonNode a = actions.Index(i);
    if (!a.IsString()) a.Fail("expected a seed as a string");
    t.actions.push_back(ParseSeedText(a.String(), file, a.path()));
  }
  const sim::JsonNode lls = root.At("log_likelihoods");
  if (lls.Size() != steps) lls.Fail("expected one per action (" + std::to_string(steps) + ")");
  for (std::size_t i = 0; i < steps; ++i) t.log_likelihoods.push_back(lls.Index(i).Number());
  const sim::JsonNode total = root.At("log_likelihood");
  t.log_likelihood = total.Number();
  if (t.log_likelihood != ast::TotalLogLikelihood(t.log_likelihoods)) total.Fail("is not the sum of log_likelihoods");
  t.event = true;
  t.event_kind = root.At("event").String();
  if (t.event_kind.empty()) root.At("event").Fail("expected the failure's kind");
  t.distance = root.At("distance").NonNegative();
  if (root.Has("proposals")) {
    const sim::JsonNode ps = root.At("proposals");
    if (ps.Size() != steps) ps.Fail("expected one proposal per action");
    for (std::size_t i = 0; i < steps; ++i) {
      const sim::JsonNode p = ps.Index(i);
      p.AllowOnly({"mean", "stddev"});
      ast::Proposal q;
      for (std::size_t d = 0; d < p.At("mean").Size(); ++d) q.mean.push_back(p.At("mean").Index(d).Number());
      for (std::size_t d = 0; d < p.At("stddev").Size(); ++d) q.stddev.push_back(p.At("stddev").Index(d).Positive());
      if (q.mean.empty() || q.mean.size() != q.stddev.size()) p.Fail("expected mean and stddev of one size");
      t.proposals.push_back(std::move(q));
    }
  }
  return t;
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
                      {"trace", TraceToJson(b.trace)}}}});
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
    f.trace = TraceFromJson(best.At("trace").json(), file, best.At("trace").path());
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
