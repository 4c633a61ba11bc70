#include "search/checkpoint.h"

#include <cmath>
#include <filesystem>

#include "search/system_factory.h"
#include "sim/config.h"
#include "sim/input.h"

namespace mldm::search {

std::string CheckpointPath(const std::string& dir, int rank, int ranks) {
  const std::string name = ranks <= 1 ? "checkpoint.json"
                                      : "checkpoint-rank-" + std::to_string(rank) + "-of-" + std::to_string(ranks) + ".json";
  return (std::filesystem::path(dir) / name).string();
}

std::string CasesFolder(int rank, int ranks) {
  return ranks <= 1 ? "cases" : "cases-rank-" + std::to_string(rank) + "-of-" + std::to_string(ranks);
}
std::string CaseFileName(const ClusterKey& key, int rank, int ranks) {
  return CasesFolder(rank, ranks) + "/" + KeyName(key) + ".json";
}
std::string PictureFileName(const ClusterKey& key) { return "pictures/" + KeyName(key) + ".png"; }

nlohmann::json CampaignSpecToJson(const CampaignSpec& s) {
  nlohmann::json j = {{"label", s.label},
                      {"solver", s.solver},
                      {"parameters", SolverParametersJson(s.solver_config)},
                      {"seed", SeedText(s.seed)},
                      {"reset_seed", SeedText(s.reset_seed)},
                      {"tree_iterations", s.tree_iterations},
                      {"iterations", s.iterations},
                      {"hours", s.hours},
                      {"cell", s.cell}};
  AddSystemSpecJson(s.system, j);
  return j;
}

namespace {

// CampaignSpecFromJson, and the number of disturbances of the system it built to check it.
CampaignSpec ReadCampaignSpec(const nlohmann::json& doc, const std::string& file, std::size_t& dims) {
  const sim::JsonNode root(doc, file, "campaign");
  root.RequireObject();
  root.AllowOnly({"system", "scenario", "planner", "configuration", "label", "solver", "parameters", "seed", "reset_seed",
                  "tree_iterations", "iterations", "hours", "cell"});
  CampaignSpec s;
  s.system = SystemSpecFromJson(root);
  s.label = root.At("label").String();
  s.solver = root.At("solver").String();
  root.At("parameters").RequireObject();
  {
    sim::ConfigRegistry registry;
    ast::RegisterSolverConfig(registry, s.solver_config, "");
    // A checkpoint written before MCTS's scale-free constant (issue 18) has no mcts.normalize:
    // its trees ran on raw Q, and they resume so.
    const nlohmann::json& parameters = root.At("parameters").json();
    if (!parameters.contains("mcts") || !parameters["mcts"].is_object() || !parameters["mcts"].contains("normalize"))
      s.solver_config.mcts.normalize = "none";
    registry.Load(parameters, file + ": campaign.parameters");
  }
  s.seed = ParseSeedText(root.At("seed").String(), file, "campaign.seed");
  s.reset_seed = ParseSeedText(root.At("reset_seed").String(), file, "campaign.reset_seed");
  s.tree_iterations = root.At("tree_iterations").Integer(1, 1000000000);
  s.iterations = root.At("iterations").Integer(0, 1000000000000LL);
  s.hours = root.At("hours").InRange(0.0, 10000.0);
  s.cell = root.At("cell").Positive();
  try {
    s.Validate();
  } catch (const sim::InputError& e) {
    throw sim::InputError(file, "campaign", "", e.what());
  }
  dims = MakeSystem(s.system, file)->Disturbances().size();  // the system's fields, checked by building it
  return s;
}

}  // namespace

CampaignSpec CampaignSpecFromJson(const nlohmann::json& doc, const std::string& file) {
  std::size_t dims = 0;
  return ReadCampaignSpec(doc, file, dims);
}

nlohmann::json TreeSummaryToJson(const TreeSummary& t) {
  nlohmann::json j = {{"index", t.index},
                      {"seed", SeedText(t.seed)},
                      {"iterations", t.iterations},
                      {"sim_steps", t.sim_steps},
                      {"replay_steps", t.replay_steps},
                      {"failures_by_kind", t.failures_by_kind},
                      {"best_log_likelihood", nullptr},
                      {"complete", t.complete},
                      {"wall_seconds", t.wall_seconds}};
  if (t.Failures() > 0) j["best_log_likelihood"] = t.best_log_likelihood;
  return j;
}

namespace {

TreeSummary TreeSummaryFromJson(const sim::JsonNode& n, bool complete_only = true) {
  n.AllowOnly({"index", "seed", "iterations", "sim_steps", "replay_steps", "failures_by_kind", "best_log_likelihood",
               "complete", "wall_seconds"});
  TreeSummary t;
  t.index = n.At("index").Integer(0, INT64_MAX);
  t.seed = ParseSeedText(n.At("seed").String(), n.file(), n.path() + ".seed");
  t.iterations = n.At("iterations").Integer(0, INT64_MAX);
  t.sim_steps = n.At("sim_steps").Integer(0, INT64_MAX);
  t.replay_steps = n.At("replay_steps").Integer(0, INT64_MAX);
  const sim::JsonNode by_kind = n.At("failures_by_kind");
  by_kind.RequireObject();
  for (const auto& [kind, count] : by_kind.json().items()) t.failures_by_kind[kind] = by_kind.At(kind).Integer(0, INT64_MAX);
  if (!n.At("best_log_likelihood").json().is_null()) t.best_log_likelihood = n.At("best_log_likelihood").Number();
  else t.best_log_likelihood = -INFINITY;
  t.complete = n.At("complete").Bool();
  if (complete_only && !t.complete) n.At("complete").Fail("a checkpoint lists only completed trees");
  t.wall_seconds = n.At("wall_seconds").NonNegative();
  return t;
}

}  // namespace

nlohmann::json TreeResultToJson(const TreeResult& t) {
  return {{"summary", TreeSummaryToJson(t.summary)}, {"clusters", ClustersToJson(t.clusters)}};
}

TreeResult TreeResultFromJson(const nlohmann::json& doc, const std::string& file) {
  const sim::JsonNode root(doc, file);
  root.AllowOnly({"summary", "clusters"});
  return {TreeSummaryFromJson(root.At("summary"), false), ClustersFromJson(root.At("clusters").json(), file)};
}

nlohmann::json CheckpointToJson(const Checkpoint& c) {
  nlohmann::json trees = nlohmann::json::array();
  for (const auto& [i, t] : c.state.trees) trees.push_back(TreeSummaryToJson(t));
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& [key, w] : c.cases)
    cases.push_back({{"kind", key.kind}, {"cell", {key.cell_x, key.cell_y}}, {"state", key.state}, {"file", w.file},
                     {"tree", w.tree}, {"ordinal", w.ordinal}});
  return {{"format", kCheckpointFormat},
          {"campaign", CampaignSpecToJson(c.spec)},
          {"rank", c.rank},
          {"ranks", c.ranks},
          {"elapsed_s", c.elapsed_s},
          {"complete", c.complete},
          {"trees", trees},
          {"clusters", ClustersToJson(c.state.clusters)},
          {"cases", cases}};
}

Checkpoint CheckpointFromJson(const nlohmann::json& doc, const std::string& file) {
  const sim::JsonNode root(doc, file);
  root.RequireObject();
  root.AllowOnly({"format", "campaign", "rank", "ranks", "elapsed_s", "complete", "trees", "clusters", "cases"});
  if (root.At("format").String() != kCheckpointFormat)
    root.At("format").Fail(std::string("expected \"") + kCheckpointFormat + "\"");
  Checkpoint c;
  std::size_t dims = 0;
  c.spec = ReadCampaignSpec(root.At("campaign").json(), file, dims);
  c.ranks = static_cast<int>(root.At("ranks").Integer(1, 1000000));
  c.rank = static_cast<int>(root.At("rank").Integer(0, c.ranks - 1));
  c.elapsed_s = root.At("elapsed_s").NonNegative();
  c.complete = root.At("complete").Bool();
  c.state = CampaignState(c.spec.cell);
  const sim::JsonNode trees = root.At("trees");
  const std::int64_t count = TreeCount(c.spec);
  for (std::size_t i = 0; i < trees.Size(); ++i) {
    TreeSummary t = TreeSummaryFromJson(trees.Index(i));
    if ((count >= 0 && t.index >= count) || t.index % c.ranks != c.rank)
      trees.Index(i).At("index").Fail("is not a tree of this campaign and rank");
    if (t.seed != TreeSeed(c.spec.seed, t.index)) trees.Index(i).At("seed").Fail("is not the tree's seed");
    if (!c.state.trees.emplace(t.index, t).second) trees.Index(i).At("index").Fail("listed twice");
  }
  c.state.clusters = ClustersFromJson(root.At("clusters").json(), file);
  if (c.state.clusters.cell() != c.spec.cell) root.At("clusters").At("cell").Fail("differs from campaign.cell");
  // A representative's proposals are replayed on the system: one value per disturbance.
  for (const auto& [key, cluster] : c.state.clusters.map())
    for (const auto& q : cluster.best.trace.proposals)
      if (q.mean.size() != dims)
        root.At("clusters").Fail("a representative's proposal has " + std::to_string(q.mean.size()) +
                                 " values a step, the system " + std::to_string(dims) + " disturbances");
  std::int64_t failures = 0;
  for (const auto& [i, t] : c.state.trees) failures += t.Failures();
  if (failures != c.state.clusters.failures())
    root.At("clusters").Fail("hold " + std::to_string(c.state.clusters.failures()) + " failures, the trees " +
                             std::to_string(failures));
  const sim::JsonNode cases = root.At("cases");
  for (std::size_t i = 0; i < cases.Size(); ++i) {
    const sim::JsonNode w = cases.Index(i);
    w.AllowOnly({"kind", "cell", "state", "file", "tree", "ordinal"});
    ClusterKey key;
    key.kind = w.At("kind").String();
    key.state = w.At("state").String();
    const sim::JsonNode cell = w.At("cell");
    if (cell.Size() != 2) cell.Fail("expected [i, j]");
    key.cell_x = cell.Index(0).Integer(INT64_MIN, INT64_MAX);
    key.cell_y = cell.Index(1).Integer(INT64_MIN, INT64_MAX);
    WrittenCase wc{w.At("file").String(), w.At("tree").Integer(0, INT64_MAX), w.At("ordinal").Integer(0, INT64_MAX)};
    const std::string expected = CaseFileName(key, c.rank, c.ranks);
    if (wc.file != expected) w.At("file").Fail("expected \"" + expected + "\"");
    c.cases[key] = wc;
  }
  return c;
}

void WriteCheckpoint(const std::string& path, const Checkpoint& c) {
  const nlohmann::json doc = CheckpointToJson(c);
  sim::WriteFileAtomic(path, [&](std::ostream& os) { os << doc.dump() << '\n'; });
}

Checkpoint ReadCheckpoint(const std::string& path) { return CheckpointFromJson(sim::ReadJsonFile(path), path); }

}  // namespace mldm::search
