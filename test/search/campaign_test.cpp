// Campaigns: clustering on hand-made failures (keys, counts, representatives, ties, merging in
// any order, the JSON round trip); a tree is the plain solver run with its split seed; the
// same master seed and budget give the same clusters with 1 and 2 threads; a campaign stopped
// after some trees and resumed from its checkpoint equals one run straight through; every
// cluster's case replays; the report lists every cluster with a picture; the robot's clusters
// carry the planner's active policy.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "ast/solver.h"
#include "search/campaign_runner.h"
#include "search/case.h"
#include "search/cluster.h"
#include "search/configuration.h"
#include "search/report.h"
#include "search/walk1d_system.h"
#include "sim/input.h"
#include "sim/scenario.h"

namespace mldm::search {
namespace {

Failure Made(const std::string& kind, double x, double y, const std::string& state, double ll, std::int64_t tree,
             std::int64_t ordinal) {
  Failure f;
  f.kind = kind;
  f.x = x;
  f.y = y;
  f.state = state;
  f.tree = tree;
  f.ordinal = ordinal;
  f.trace.reset_seed = 1;
  f.trace.actions = {static_cast<std::uint64_t>(tree * 1000 + ordinal + 1)};
  f.trace.log_likelihoods = {ll};
  f.trace.log_likelihood = ll;
  f.trace.event = true;
  f.trace.event_kind = kind;
  return f;
}

TEST(Clusters, KeyIsKindCellAndState) {
  const double cell = 5.0;
  EXPECT_EQ(KeyOf(Made("stuck", 12.0, 3.0, "global", -1, 0, 0), cell), (ClusterKey{"stuck", 2, 0, "global"}));
  // Cells are floor(v / cell): negative places fall in negative cells, a bound in the upper cell.
  EXPECT_EQ(KeyOf(Made("stuck", -0.1, -5.0, "local", -1, 0, 0), cell), (ClusterKey{"stuck", -1, -1, "local"}));
  EXPECT_EQ(KeyOf(Made("stuck", 10.0, 4.999, "local", -1, 0, 0), cell), (ClusterKey{"stuck", 2, 0, "local"}));
  EXPECT_EQ(KeyName({"stuck", 12, -3, "global"}), "stuck-x12-ym3-global");
  EXPECT_EQ(KeyName({"crossing", 10, 0, "up"}), "crossing-x10-y0-up");
}

TEST(Clusters, CountsAndKeepsTheMostLikely) {
  Clusters c(5.0);
  c.Add(Made("stuck", 1, 1, "global", -30, 0, 0));
  c.Add(Made("stuck", 2, 4, "global", -20, 0, 1));     // same cluster, more likely
  c.Add(Made("stuck", 3, 3, "global", -25, 0, 2));     // same cluster, less likely than -20
  c.Add(Made("stuck", 3, 3, "local", -40, 0, 3));      // another state
  c.Add(Made("collision", 3, 3, "global", -50, 0, 4)); // another kind
  c.Add(Made("stuck", 6, 3, "global", -10, 0, 5));     // another cell
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.failures(), 6);
  const Cluster& g = c.map().at({"stuck", 0, 0, "global"});
  EXPECT_EQ(g.count, 3);
  EXPECT_EQ(g.best.trace.log_likelihood, -20);
  EXPECT_EQ(g.best.ordinal, 1);
  const auto ranked = c.Ranked();
  ASSERT_EQ(ranked.size(), 4u);
  EXPECT_EQ(ranked[0]->best.trace.log_likelihood, -10);
  EXPECT_EQ(ranked[1]->best.trace.log_likelihood, -20);
  EXPECT_EQ(ranked[2]->key.state, "local");
  EXPECT_EQ(ranked[3]->key.kind, "collision");
}

TEST(Clusters, TiesGoToTheLowerTreeThenTheEarlierFailure) {
  Clusters a(1.0), b(1.0);
  a.Add(Made("hazard", 0.5, 0.5, "none", -7, 3, 9));
  b.Add(Made("hazard", 0.2, 0.2, "none", -7, 2, 5));
  b.Add(Made("hazard", 0.3, 0.3, "none", -7, 2, 4));
  Clusters ab = a, ba = b;
  ab.Merge(b);
  ba.Merge(a);
  for (const Clusters* m : {&ab, &ba}) {
    const Cluster& c = m->map().begin()->second;
    EXPECT_EQ(c.count, 3);
    EXPECT_EQ(c.best.tree, 2);
    EXPECT_EQ(c.best.ordinal, 4);
  }
  EXPECT_EQ(ClustersToJson(ab), ClustersToJson(ba));
}

TEST(Clusters, JsonRoundTripAndBadDocuments) {
  Clusters c(2.5);
  c.Add(Made("stuck", 1, -1, "global", -3.25, 1, 0));
  c.Add(Made("stuck", 1.5, -2, "global", -4, 1, 1));
  c.Add(Made("oscillation", 100, 7, "local", -1e3, 4, 2));
  const nlohmann::json doc = ClustersToJson(c);
  const Clusters back = ClustersFromJson(doc, "test.json");
  EXPECT_EQ(ClustersToJson(back), doc);
  EXPECT_EQ(back.failures(), 3);

  nlohmann::json bad = doc;
  bad["clusters"][0]["cell"] = {7, 7};
  EXPECT_THROW(ClustersFromJson(bad, "test.json"), sim::InputError);
  bad = doc;
  bad["clusters"][0]["best"]["trace"]["log_likelihood"] = 0.5;  // not the sum of the steps
  try {
    ClustersFromJson(bad, "test.json");
    FAIL() << "accepted a wrong total";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("log_likelihood"), std::string::npos) << e.what();
  }
}

CampaignSpec Walk1dCampaign(const std::string& solver = "mcts", std::int64_t iterations = 2400, std::int64_t tree = 300) {
  CampaignSpec s;
  s.system.kind = "walk1d";
  ast::Walk1dParams params;
  params.threshold = 6.0;
  params.horizon = 20;
  s.system.configuration = Walk1dConfigurationJson(params);
  s.solver = solver;
  s.solver_config.cem.population = 50;
  s.seed = 11;
  s.tree_iterations = tree;
  s.iterations = iterations;
  s.cell = 1.0;
  return s;
}

// A campaign's results without what depends on the clock.
nlohmann::json Repeatable(nlohmann::json checkpoint) {
  checkpoint.erase("elapsed_s");
  for (auto& t : checkpoint["trees"]) t.erase("wall_seconds");
  return checkpoint;
}

struct TempDir {
  std::string path;
  explicit TempDir(const std::string& name)
      : path((std::filesystem::temp_directory_path() / ("mldm-campaign-" + name + "-" + std::to_string(::getpid()))).string()) {
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

RunOutcome RunIn(const CampaignSpec& spec, const std::string& dir, int threads, std::int64_t stop_after = 0,
               const Checkpoint* resume = nullptr) {
  RunOptions o;
  o.out = dir;
  o.threads = threads;
  o.progress_s = 0.01;
  o.stop_after_trees = stop_after;
  return RunCampaign(spec, o, resume);
}

TEST(Campaign, TreesAndTheirBudgets) {
  CampaignSpec s = Walk1dCampaign("mcts", 1000, 300);
  EXPECT_EQ(TreeCount(s), 4);
  EXPECT_EQ(TreeIterations(s, 0), 300);
  EXPECT_EQ(TreeIterations(s, 3), 100);
  std::set<std::uint64_t> seeds;
  for (int i = 0; i < 100; ++i) seeds.insert(TreeSeed(s.seed, i));
  EXPECT_EQ(seeds.size(), 100u);
  EXPECT_NE(TreeSeed(1, 0), TreeSeed(2, 0));
  s.iterations = 0;
  s.hours = 0.5;
  EXPECT_EQ(TreeCount(s), -1);
  EXPECT_EQ(TreeIterations(s, 7), 300);
  s.hours = 0.0;
  EXPECT_THROW(s.Validate(), sim::InputError);  // no budget
  s = Walk1dCampaign();
  s.cell = 0.0;
  EXPECT_THROW(s.Validate(), sim::InputError);
}

// Watching the steps changes nothing: a tree finds what the solver alone finds with the tree's
// seed and budget, and its clusters count every failure the solver counted.
TEST(Campaign, ATreeIsThePlainSolverRunWithItsSeed) {
  for (const std::string solver : {"mcts", "random", "cem"}) {
    const CampaignSpec spec = Walk1dCampaign(solver);
    std::unique_ptr<System> system = MakeSystem(spec.system, "test");
    const std::atomic<bool> stop{false};
    const TreeResult tree = RunTree(spec, *system, 2, stop);
    ast::SolverConfig config = spec.solver_config;
    config.seed = TreeSeed(spec.seed, 2);
    config.budget = {static_cast<int>(spec.tree_iterations), 0, 0.0};
    const ast::SolverResult plain = ast::MakeSolver(solver, config)->Solve(*system);
    EXPECT_EQ(tree.summary.iterations, plain.stats.iterations) << solver;
    EXPECT_EQ(tree.summary.sim_steps, plain.stats.sim_steps) << solver;
    EXPECT_EQ(tree.summary.failures_by_kind, plain.stats.failures_by_kind) << solver;
    EXPECT_EQ(tree.clusters.failures(), tree.summary.Failures()) << solver;
    ASSERT_FALSE(plain.failures.empty()) << solver;
    const std::vector<const Cluster*> ranked = tree.clusters.Ranked();
    ASSERT_FALSE(ranked.empty());
    // The most likely failure overall is the representative of the first cluster.
    EXPECT_EQ(ranked.front()->best.trace, plain.failures.front()) << solver;
  }
}

TEST(Campaign, TheSameClustersWhateverTheThreads) {
  const CampaignSpec spec = Walk1dCampaign();
  TempDir one("threads1"), two("threads2");
  const RunOutcome a = RunIn(spec, one.path, 1);
  const RunOutcome b = RunIn(spec, two.path, 2);
  EXPECT_FALSE(a.interrupted);
  EXPECT_TRUE(a.checkpoint.complete);
  EXPECT_EQ(a.checkpoint.state.trees.size(), 8u);
  EXPECT_GT(a.checkpoint.state.clusters.size(), 2u);
  EXPECT_EQ(Repeatable(CheckpointToJson(a.checkpoint)), Repeatable(CheckpointToJson(b.checkpoint)));
  // And the case files are the same, byte for byte.
  for (const auto& [key, w] : a.checkpoint.cases) {
    std::ifstream fa(std::filesystem::path(one.path) / w.file), fb(std::filesystem::path(two.path) / w.file);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_FALSE(sa.str().empty());
    EXPECT_EQ(sa.str(), sb.str()) << w.file;
  }
}

TEST(Campaign, CheckpointThenResumeEqualsAnUninterruptedRun) {
  for (const std::string solver : {"mcts", "cem"}) {
    const CampaignSpec spec = Walk1dCampaign(solver);
    TempDir straight("straight-" + solver), stopped("stopped-" + solver);
    const RunOutcome full = RunIn(spec, straight.path, 2);

    const RunOutcome first = RunIn(spec, stopped.path, 1, 3);  // stops after 3 trees, as Ctrl-C would
    EXPECT_TRUE(first.interrupted);
    EXPECT_FALSE(first.checkpoint.complete);
    EXPECT_EQ(first.checkpoint.state.trees.size(), 3u);
    const Checkpoint saved = ReadCheckpoint(CheckpointPath(stopped.path));
    EXPECT_EQ(CheckpointToJson(saved), CheckpointToJson(first.checkpoint));
    // Every case the checkpoint lists is there.
    for (const auto& [key, w] : saved.cases) EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(stopped.path) / w.file));

    const RunOutcome second = RunIn(saved.spec, stopped.path, 2, 0, &saved);
    EXPECT_FALSE(second.interrupted);
    EXPECT_TRUE(second.checkpoint.complete);
    EXPECT_EQ(Repeatable(CheckpointToJson(second.checkpoint)), Repeatable(CheckpointToJson(full.checkpoint))) << solver;
    // A finished campaign resumed does nothing more.
    const Checkpoint done = ReadCheckpoint(CheckpointPath(stopped.path));
    const RunOutcome third = RunIn(done.spec, stopped.path, 2, 0, &done);
    EXPECT_EQ(Repeatable(CheckpointToJson(third.checkpoint)), Repeatable(CheckpointToJson(full.checkpoint)));
  }
}

TEST(Campaign, ACheckpointFromBeforeTheScaleFreeConstantResumesOnRawQ) {
  const CampaignSpec spec = Walk1dCampaign("mcts");
  nlohmann::json doc = CampaignSpecToJson(spec);
  EXPECT_EQ(CampaignSpecFromJson(doc, "new.json").solver_config.mcts.normalize, "siblings");
  // A checkpoint of before issue 18 has no mcts.normalize: its trees ran on raw Q.
  doc["parameters"]["mcts"].erase("normalize");
  doc["parameters"]["mcts"]["c"] = 300.0;
  const CampaignSpec old = CampaignSpecFromJson(doc, "old.json");
  EXPECT_EQ(old.solver_config.mcts.normalize, "none");
  EXPECT_EQ(old.solver_config.mcts.c, 300.0);
}

TEST(Campaign, EveryClusterHasACaseThatReplays) {
  const CampaignSpec spec = Walk1dCampaign("mcts", 1200, 300);
  TempDir dir("cases");
  const RunOutcome r = RunIn(spec, dir.path, 2);
  ASSERT_EQ(r.checkpoint.cases.size(), r.checkpoint.state.clusters.size());
  for (const auto& [key, cluster] : r.checkpoint.state.clusters.map()) {
    const WrittenCase& w = r.checkpoint.cases.at(key);
    EXPECT_TRUE(w.Holds(cluster.best));
    const std::string path = (std::filesystem::path(dir.path) / w.file).string();
    const Case c = ReadCase(path);
    EXPECT_EQ(c.trace, cluster.best.trace);
    EXPECT_EQ(c.solver_seed, TreeSeed(spec.seed, cluster.best.tree));
    std::unique_ptr<System> system = MakeCaseSystem(c, path);
    EXPECT_TRUE(ReplayCase(*system, c).Reproduced()) << path;
    EXPECT_EQ(c.event.kind, key.kind);
    EXPECT_EQ(KeyOf({key.kind, c.event.x, c.event.y, 0, key.state, {}, 0, 0}, spec.cell), key);
  }
}

TEST(Campaign, ReportListsEveryClusterWithAPicture) {
  const CampaignSpec spec = Walk1dCampaign("mcts", 900, 300);
  TempDir dir("report");
  const RunOutcome r = RunIn(spec, dir.path, 2);
  ReportInput in = MakeReportInput(r.checkpoint, r.partial);
  in.threads = 2;
  const ReportFiles files = WriteReport(dir.path, in, 2);
  const auto& clusters = files.doc["clusters"];
  ASSERT_EQ(clusters.size(), r.checkpoint.state.clusters.size());
  EXPECT_EQ(files.pictures.size(), clusters.size());
  std::ifstream md(files.markdown);
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("| # | kind | place | state | best log-likelihood | count | case |"), std::string::npos);
  double previous = INFINITY;
  std::int64_t total = 0;
  for (const auto& c : clusters) {
    EXPECT_LE(c["best_log_likelihood"].get<double>(), previous);  // most likely first
    previous = c["best_log_likelihood"].get<double>();
    total += c["count"].get<std::int64_t>();
    EXPECT_TRUE(std::filesystem::file_size(std::filesystem::path(dir.path) / c["picture"].get<std::string>()) > 1000);
    EXPECT_NE(text.str().find("](" + c["picture"].get<std::string>() + ")"), std::string::npos);
    EXPECT_NE(text.str().find("[" + c["case"].get<std::string>() + "]"), std::string::npos);
    EXPECT_TRUE(c["state"] == "up" || c["state"] == "down");
  }
  EXPECT_EQ(total, files.doc["failures"].get<std::int64_t>());
  EXPECT_EQ(files.doc["iterations"], 900);
  EXPECT_TRUE(files.doc["complete"].get<bool>());
}

TEST(Campaign, RobotClustersCarryTheActivePolicy) {
  Configuration config;
  config.Load("", {"stress.horizon_s=30", "stress.stuck_window_s=3"});
  CampaignSpec spec;
  spec.system = RobotSpecOf(sim::LoadScenario("maze:3").source, config);  // planner mldm, the default
  spec.label = "maze, mldm";
  spec.seed = 3;  // finds a stuck case in these 12 iterations
  spec.tree_iterations = 3;
  spec.iterations = 12;
  spec.cell = 5.0;
  TempDir dir("robot");
  const RunOutcome r = RunIn(spec, dir.path, 2);
  ASSERT_GT(r.checkpoint.state.clusters.size(), 0u);
  for (const auto& [key, c] : r.checkpoint.state.clusters.map()) {
    EXPECT_TRUE(key.state == "local" || key.state == "global" || key.state == "none") << key.state;
    const std::string path = (std::filesystem::path(dir.path) / r.checkpoint.cases.at(key).file).string();
    const Case cs = ReadCase(path);
    std::unique_ptr<System> system = MakeCaseSystem(cs, path);
    EXPECT_TRUE(ReplayCase(*system, cs).Reproduced());
    EXPECT_EQ(system->FailureState(), key.state);  // after the replay: the state at the failure
  }
}

}  // namespace
}  // namespace mldm::search
