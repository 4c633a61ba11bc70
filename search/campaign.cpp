#include "search/campaign.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_for_each.h>
#include <tbb/task_arena.h>

#include "sim/config.h"
#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::search {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The system as the solver sees it, watching every step: at each step into a failure it asks
// the system where it happened and in which state, and clusters it, building the failure's
// trace (the actions and per-step log-likelihoods since Reset, which it keeps in step with
// Save and Restore) only when it would become its cluster's representative. Each failure the
// solver counts is exactly one such step: the solvers end an episode at its failure, and MCTS
// never steps again from a terminal node, so every failure is seen once.
class Collector final : public ast::Simulation {
 public:
  Collector(System& system, double cell, std::int64_t tree)
      : system_(system), kinds_(system.EventKinds()), clusters_(cell), tree_(tree), by_kind_(kinds_.size(), 0) {}

  std::vector<ast::Disturbance> Disturbances() const override { return system_.Disturbances(); }
  std::vector<std::string> EventKinds() const override { return kinds_; }
  void Reset(std::uint64_t seed) override {
    system_.Reset(seed);
    reset_seed_ = seed;
    actions_.clear();
    log_likelihoods_.clear();
    proposals_.clear();
  }
  ast::StepResult Step(std::uint64_t action_seed) override {
    const ast::StepResult r = system_.Step(action_seed);
    After(action_seed, r, nullptr);
    return r;
  }
  bool AcceptsProposal() const override { return system_.AcceptsProposal(); }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    const ast::StepResult r = system_.StepUnder(action_seed, proposal);
    After(action_seed, r, &proposal);
    return r;
  }
  std::span<const double> LastDisturbance() const override { return system_.LastDisturbance(); }
  double Distance() const override { return system_.Distance(); }
  std::shared_ptr<const ast::SimState> Save() const override {
    auto s = std::make_shared<State>();
    s->inner = system_.Save();
    s->actions = actions_;
    s->log_likelihoods = log_likelihoods_;
    s->proposals = proposals_;
    return s;
  }
  void Restore(const ast::SimState& state) override {
    const auto* s = dynamic_cast<const State*>(&state);
    if (!s) throw std::invalid_argument("campaign: not a state of this system");
    system_.Restore(*s->inner);
    actions_ = s->actions;
    log_likelihoods_ = s->log_likelihoods;
    proposals_ = s->proposals;
  }

  const Clusters& clusters() const { return clusters_; }
  std::int64_t failures() const { return failures_; }
  const std::vector<std::int64_t>& by_kind() const { return by_kind_; }
  double best() const { return best_; }

 private:
  struct State : ast::SimState {
    std::shared_ptr<const ast::SimState> inner;
    std::vector<std::uint64_t> actions;
    std::vector<double> log_likelihoods;
    std::vector<ast::Proposal> proposals;
  };

  void After(std::uint64_t action, const ast::StepResult& r, const ast::Proposal* proposal) {
    actions_.push_back(action);
    log_likelihoods_.push_back(r.log_likelihood);
    if (proposal) proposals_.push_back(*proposal);
    if (!r.event) return;
    const EventInfo event = system_.Event();
    Failure f;
    f.kind = kinds_.at(static_cast<std::size_t>(r.event_kind));
    f.x = event.x;
    f.y = event.y;
    f.time_s = event.time_s;
    f.state = system_.FailureState();
    f.tree = tree_;
    f.ordinal = failures_++;
    ++by_kind_[static_cast<std::size_t>(r.event_kind)];
    const double ll = ast::TotalLogLikelihood(log_likelihoods_);
    best_ = std::max(best_, ll);
    const ClusterKey key = KeyOf(f, clusters_.cell());
    if (!clusters_.WouldKeep(key, ll, f.tree, f.ordinal)) {
      clusters_.Count(key);
      return;
    }
    ast::Trace& t = f.trace;
    t.reset_seed = reset_seed_;
    t.actions = actions_;
    // An episode is replayed under proposals only if every step had one (the cross-entropy
    // method's always do); a mix cannot be written as a case.
    if (proposals_.size() == actions_.size()) t.proposals = proposals_;
    else if (!proposals_.empty()) throw std::logic_error("campaign: an episode mixes nominal steps and proposals");
    t.log_likelihoods = log_likelihoods_;
    t.log_likelihood = ll;
    t.event = true;
    t.event_kind = f.kind;
    t.distance = r.distance;
    clusters_.Add(f);
  }

  System& system_;
  std::vector<std::string> kinds_;
  Clusters clusters_;
  std::int64_t tree_;
  std::uint64_t reset_seed_ = 0;
  std::vector<std::uint64_t> actions_;
  std::vector<double> log_likelihoods_;
  std::vector<ast::Proposal> proposals_;
  std::int64_t failures_ = 0;
  std::vector<std::int64_t> by_kind_;
  double best_ = -INFINITY;
};

std::string Shown(double v) { return nlohmann::json(v).dump(); }

}  // namespace

void CampaignSpec::Validate() const {
  const std::string where = "search";
  const auto& names = ast::SolverNames();
  if (std::find(names.begin(), names.end(), solver) == names.end())
    throw sim::InputError(where, "--solver", solver, "expected mcts, random or cem");
  if (tree_iterations < 1 || tree_iterations > 1000000000)
    throw sim::InputError(where, "--tree-iterations", std::to_string(tree_iterations), "must be in [1, 1e9]");
  if (iterations < 0 || iterations > 1000000000000LL)
    throw sim::InputError(where, "--iterations", std::to_string(iterations), "must be in [1, 1e12]");
  if (!std::isfinite(hours) || hours < 0.0 || hours > 10000.0)
    throw sim::InputError(where, "--hours", Shown(hours), "must be in (0, 10000]");
  if ((iterations > 0) == (hours > 0.0))
    throw sim::InputError(where, "budget", "", "give exactly one of --iterations and --hours");
  if (!std::isfinite(cell) || cell <= 0.0 || cell > 1e6)
    throw sim::InputError(where, "--cell", Shown(cell), "must be in (0, 1e6]");
  ast::SolverConfig check = solver_config;
  check.budget = {1, 0, 0.0};
  check.monitor = nullptr;
  check.Validate();
}

std::uint64_t TreeSeed(std::uint64_t master, std::int64_t tree) {
  return sim::Mix64(sim::SplitSeed(master, "search.tree") + static_cast<std::uint64_t>(tree));
}

std::int64_t TreeCount(const CampaignSpec& spec) {
  if (spec.iterations <= 0) return -1;
  return (spec.iterations + spec.tree_iterations - 1) / spec.tree_iterations;
}

std::int64_t TreeIterations(const CampaignSpec& spec, std::int64_t tree) {
  const std::int64_t n = TreeCount(spec);
  if (n > 0 && tree == n - 1) return spec.iterations - (n - 1) * spec.tree_iterations;
  return spec.tree_iterations;
}

nlohmann::json SolverParametersJson(const ast::SolverConfig& config) {
  ast::SolverConfig copy = config;
  sim::ConfigRegistry registry;
  ast::RegisterSolverConfig(registry, copy, "");
  return registry.ToJson();
}

std::int64_t TreeSummary::Failures() const { return TotalCount(failures_by_kind); }

void LiveTree::Clear() {
  iterations.store(0, std::memory_order_relaxed);
  sim_steps.store(0, std::memory_order_relaxed);
  for (auto& f : failures) f.store(0, std::memory_order_relaxed);
  best.store(-INFINITY, std::memory_order_relaxed);
}

TreeResult RunTree(const CampaignSpec& spec, System& system, std::int64_t tree, const std::atomic<bool>& stop,
                   LiveTree* live) {
  Collector collector(system, spec.cell, tree);
  ast::SolverConfig config = spec.solver_config;
  config.seed = TreeSeed(spec.seed, tree);
  config.reset_seed = spec.reset_seed;
  const std::int64_t budget = TreeIterations(spec, tree);
  config.budget = {static_cast<int>(budget), 0, 0.0};
  config.top_k = 1;  // the collector keeps every failure; the solver's own list is not used
  config.monitor = [&](const ast::Stats& s) {
    if (live) {
      live->iterations.store(s.iterations, std::memory_order_relaxed);
      live->sim_steps.store(s.sim_steps, std::memory_order_relaxed);
      const auto& by_kind = collector.by_kind();
      for (std::size_t k = 0; k < by_kind.size() && k < live->failures.size(); ++k)
        live->failures[k].store(by_kind[k], std::memory_order_relaxed);
      live->best.store(collector.best(), std::memory_order_relaxed);
    }
    return !stop.load(std::memory_order_relaxed);
  };
  const ast::SolverResult result = ast::MakeSolver(spec.solver, config)->Solve(collector);
  TreeResult out{{}, collector.clusters()};
  TreeSummary& t = out.summary;
  t.index = tree;
  t.seed = config.seed;
  t.iterations = result.stats.iterations;
  t.sim_steps = result.stats.sim_steps;
  t.replay_steps = result.stats.replay_steps;
  t.failures_by_kind = result.stats.failures_by_kind;
  t.best_log_likelihood = collector.best();
  t.complete = result.stats.iterations >= budget;
  t.wall_seconds = result.stats.wall_seconds;
  if (t.Failures() != collector.failures() || collector.clusters().failures() != collector.failures())
    throw std::logic_error("campaign: the solver counted " + std::to_string(t.Failures()) + " failures, the steps " +
                           std::to_string(collector.failures()));
  return out;
}

void CampaignState::Add(const TreeResult& tree) {
  if (!trees.emplace(tree.summary.index, tree.summary).second)
    throw std::logic_error("campaign: tree " + std::to_string(tree.summary.index) + " added twice");
  clusters.Merge(tree.clusters);
}

void CampaignState::Merge(const CampaignState& other) {
  for (const auto& [index, t] : other.trees)
    if (!trees.emplace(index, t).second) throw std::logic_error("campaign: tree " + std::to_string(index) + " merged twice");
  clusters.Merge(other.clusters);
}

std::int64_t CampaignState::Iterations() const {
  std::int64_t n = 0;
  for (const auto& [i, t] : trees) n += t.iterations;
  return n;
}

std::int64_t CampaignState::SimSteps() const {
  std::int64_t n = 0;
  for (const auto& [i, t] : trees) n += t.sim_steps;
  return n;
}

std::int64_t CampaignState::ReplaySteps() const {
  std::int64_t n = 0;
  for (const auto& [i, t] : trees) n += t.replay_steps;
  return n;
}

std::map<std::string, std::int64_t> CampaignState::FailuresByKind() const {
  std::map<std::string, std::int64_t> out;
  for (const auto& [i, t] : trees)
    for (const auto& [kind, n] : t.failures_by_kind) out[kind] += n;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Files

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
  nlohmann::json j = {{"system", s.system.kind},
                      {"configuration", s.system.configuration},
                      {"label", s.label},
                      {"solver", s.solver},
                      {"parameters", SolverParametersJson(s.solver_config)},
                      {"seed", SeedText(s.seed)},
                      {"reset_seed", SeedText(s.reset_seed)},
                      {"tree_iterations", s.tree_iterations},
                      {"iterations", s.iterations},
                      {"hours", s.hours},
                      {"cell", s.cell}};
  if (s.system.kind == "robot") {
    j["scenario"] = s.system.scenario;
    j["planner"] = s.system.planner;
  }
  return j;
}

CampaignSpec CampaignSpecFromJson(const nlohmann::json& doc, const std::string& file) {
  const sim::JsonNode root(doc, file, "campaign");
  root.RequireObject();
  root.AllowOnly({"system", "scenario", "planner", "configuration", "label", "solver", "parameters", "seed", "reset_seed",
                  "tree_iterations", "iterations", "hours", "cell"});
  CampaignSpec s;
  s.system.kind = root.At("system").String();
  if (s.system.kind != "robot" && s.system.kind != "walk1d") root.At("system").Fail("expected \"robot\" or \"walk1d\"");
  root.At("configuration").RequireObject();
  s.system.configuration = root.At("configuration").json();
  if (s.system.kind == "robot") {
    root.At("scenario").RequireObject();
    s.system.scenario = root.At("scenario").json();
    s.system.planner = root.At("planner").String();
  }
  s.label = root.At("label").String();
  s.solver = root.At("solver").String();
  root.At("parameters").RequireObject();
  {
    sim::ConfigRegistry registry;
    ast::RegisterSolverConfig(registry, s.solver_config, "");
    registry.Load(root.At("parameters").json(), file + ": campaign.parameters");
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
  MakeSystem(s.system, file);  // the system's fields, checked by building it
  return s;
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
  c.spec = CampaignSpecFromJson(root.At("campaign").json(), file);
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
  const std::size_t dims = MakeSystem(c.spec.system, file)->Disturbances().size();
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

Case ClusterCase(System& system, const CampaignSpec& spec, const Cluster& cluster) {
  Case c = CaseFromTrace(system, spec.system, cluster.best.trace);
  c.solver = spec.solver;
  c.solver_seed = TreeSeed(spec.seed, cluster.best.tree);
  c.rank = 1;
  ast::SolverConfig config = spec.solver_config;
  config.budget = {static_cast<int>(TreeIterations(spec, cluster.best.tree)), 0, 0.0};
  c.solver_parameters = SolverParametersJson(config);
  return c;
}

std::vector<std::string> WriteClusterCases(const CampaignSpec& spec, const Clusters& clusters, const std::string& dir,
                                           std::map<ClusterKey, WrittenCase>& cases, int threads, int rank, int ranks) {
  std::vector<const Cluster*> todo;
  for (const auto& [key, c] : clusters.map()) {
    const auto it = cases.find(key);
    if (it == cases.end() || !it->second.Holds(c.best)) todo.push_back(&c);
  }
  if (todo.empty()) return {};
  const std::filesystem::path folder = std::filesystem::path(dir) / CasesFolder(rank, ranks);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw sim::InputError(folder.string(), "", "", "cannot create the folder: " + ec.message());
  std::vector<std::string> problems(todo.size());
  std::vector<bool> written(todo.size(), false);
  tbb::enumerable_thread_specific<std::unique_ptr<System>> systems;
  auto write = [&](std::size_t i) {
    std::unique_ptr<System>& system = systems.local();
    if (!system) system = MakeSystem(spec.system, "search");
    const Cluster& cl = *todo[i];
    try {
      const Case c = ClusterCase(*system, spec, cl);
      WriteCase((std::filesystem::path(dir) / CaseFileName(cl.key, rank, ranks)).string(), c);
      written[i] = true;
    } catch (const std::runtime_error& e) {
      problems[i] = KeyName(cl.key) + ": " + e.what();
    }
  };
  if (threads == 1) {
    for (std::size_t i = 0; i < todo.size(); ++i) write(i);
  } else {
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t i) { write(i); }); });
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < todo.size(); ++i) {
    if (written[i]) cases[todo[i]->key] = {CaseFileName(todo[i]->key, rank, ranks), todo[i]->best.tree, todo[i]->best.ordinal};
    else out.push_back(problems[i]);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Running

RunOutcome RunCampaign(const CampaignSpec& spec, const RunOptions& o, const Checkpoint* resume) {
  spec.Validate();
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks) throw std::invalid_argument("RunCampaign: bad rank");
  if (o.out.empty()) throw sim::InputError("search", "--out", "", "give the campaign's directory");
  Checkpoint ck;
  if (resume) {
    ck = *resume;
    if (ck.rank != o.rank || ck.ranks != o.ranks)
      throw sim::InputError(CheckpointPath(o.out, o.rank, o.ranks), "ranks", std::to_string(ck.ranks),
                            "the checkpoint is of another number of processes than " + std::to_string(o.ranks));
  } else {
    ck.spec = spec;
    ck.state = CampaignState(spec.cell);
    ck.rank = o.rank;
    ck.ranks = o.ranks;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw sim::InputError(o.out, "--out", o.out, "cannot create the directory: " + ec.message());
  if (resume) {
    // The temporary files of writes that a kill -9 cut short: this rank's checkpoint's and
    // cases', and on rank 0 the merged cases' and the pictures'.
    sim::RemoveStaleTemporaries(o.out, std::filesystem::path(CheckpointPath(o.out, o.rank, o.ranks)).filename().string());
    if (o.ranks > 1) sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / CasesFolder(o.rank, o.ranks)).string());
    if (o.rank == 0) {
      sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / "cases").string());
      sim::RemoveStaleTemporaries((std::filesystem::path(o.out) / "pictures").string());
    }
  }

  const int threads = o.threads > 0 ? o.threads : static_cast<int>(tbb::info::default_concurrency());
  const std::vector<std::string> kinds = MakeSystem(spec.system, "search")->EventKinds();
  const auto t0 = Clock::now();
  const double before_s = ck.elapsed_s;
  const std::int64_t total = TreeCount(spec);
  const double budget_s = spec.hours * 3600.0;
  std::int64_t my_trees = -1;  // this rank's share of an iteration budget
  std::int64_t my_iterations = 0;
  if (total >= 0) {
    my_trees = o.rank < total ? (total - o.rank + o.ranks - 1) / o.ranks : 0;
    my_iterations = my_trees * spec.tree_iterations;
    if (total > 0 && (total - 1) % o.ranks == o.rank) my_iterations -= spec.tree_iterations - TreeIterations(spec, total - 1);
  }
  // Whether this rank's budget is spent: all its trees done, or (an hours budget) the time up.
  auto all_done = [&](const CampaignState& state, double elapsed_s) {
    return total >= 0 ? static_cast<std::int64_t>(state.trees.size()) == my_trees : elapsed_s >= budget_s;
  };

  std::mutex mu;  // guards ck.state, cursor, running, partial, session_done
  std::condition_variable done_cv;
  std::atomic<bool> stop{false};
  bool finished = false, interrupted = false;
  std::int64_t cursor = o.rank, running = 0, session_done = 0;
  std::int64_t session_iterations_before = ck.state.Iterations(), session_steps_before = ck.state.SimSteps();
  std::vector<TreeResult> partial;
  std::vector<std::unique_ptr<LiveTree>> live;
  for (int k = 0; k < threads + 1; ++k) live.push_back(std::make_unique<LiveTree>(kinds.size()));

  // Under `mu`: the next tree of this rank to run, or -1.
  auto next_tree = [&]() -> std::int64_t {
    if (stop.load()) return -1;
    if (budget_s > 0.0 && before_s + Since(t0) >= budget_s) return -1;
    while (total < 0 || cursor < total) {
      const std::int64_t i = cursor;
      cursor += o.ranks;
      if (!ck.state.trees.count(i)) return i;
    }
    return -1;
  };

  std::exception_ptr error;             // the runner's
  std::exception_ptr checkpoint_error;  // the coordinator's
  tbb::task_arena arena(threads);
  std::thread runner([&] {
    try {
      arena.execute([&] {
        std::vector<std::int64_t> first;
        {
          std::lock_guard<std::mutex> lock(mu);
          for (int k = 0; k < threads; ++k) {
            const std::int64_t i = next_tree();
            if (i < 0) break;
            first.push_back(i);
          }
          running = static_cast<std::int64_t>(first.size());
        }
        tbb::enumerable_thread_specific<std::unique_ptr<System>> systems;
        tbb::parallel_for_each(first.begin(), first.end(), [&](std::int64_t i, tbb::feeder<std::int64_t>& feeder) {
          try {
            std::unique_ptr<System>& system = systems.local();
            if (!system) system = MakeSystem(spec.system, "search");
            const int slot = std::clamp(tbb::this_task_arena::current_thread_index(), 0, threads);
            LiveTree* lt = live[static_cast<std::size_t>(slot)].get();
            TreeResult r = RunTree(spec, *system, i, stop, lt);
            std::lock_guard<std::mutex> lock(mu);
            lt->Clear();
            --running;
            if (r.summary.complete) {
              ck.state.Add(r);
              ++session_done;
              if (o.stop_after_trees > 0 && session_done >= o.stop_after_trees) stop = true;
            } else {
              partial.push_back(std::move(r));
            }
            const std::int64_t j = next_tree();
            if (j >= 0) {
              ++running;
              feeder.add(j);
            }
          } catch (...) {
            stop = true;
            throw;
          }
        });
      });
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu);
    finished = true;
    done_cv.notify_all();
  });

  // Under `mu`: the figures of a progress report.
  std::map<ClusterKey, WrittenCase> cases = ck.cases;
  auto status = [&]() {
    CampaignStatus s;
    s.elapsed_s = before_s + Since(t0);
    s.iterations = ck.state.Iterations();
    s.sim_steps = ck.state.SimSteps();
    s.failures_by_kind = ck.state.FailuresByKind();
    double best = -INFINITY;
    for (const auto& [key, c] : ck.state.clusters.map()) best = std::max(best, c.best.trace.log_likelihood);
    for (const auto& t : partial) {
      s.iterations += t.summary.iterations;
      s.sim_steps += t.summary.sim_steps;
      for (const auto& [kind, n] : t.summary.failures_by_kind) s.failures_by_kind[kind] += n;
      best = std::max(best, t.summary.best_log_likelihood);
    }
    for (const auto& lt : live) {
      s.iterations += lt->iterations.load(std::memory_order_relaxed);
      s.sim_steps += lt->sim_steps.load(std::memory_order_relaxed);
      for (std::size_t k = 0; k < kinds.size(); ++k) {
        const std::int64_t n = lt->failures[k].load(std::memory_order_relaxed);
        if (n > 0) s.failures_by_kind[kinds[k]] += n;
      }
      best = std::max(best, lt->best.load(std::memory_order_relaxed));
    }
    s.has_best = std::isfinite(best);
    s.best_log_likelihood = s.has_best ? best : 0.0;
    const double session = Since(t0);
    if (session > 0) {
      s.iterations_per_s = static_cast<double>(s.iterations - session_iterations_before) / session;
      s.sim_steps_per_s = static_cast<double>(s.sim_steps - session_steps_before) / session;
    }
    if (budget_s > 0.0) s.remaining_s = std::max(0.0, budget_s - s.elapsed_s);
    else if (s.iterations_per_s > 0) s.remaining_s = static_cast<double>(std::max<std::int64_t>(0, my_iterations - s.iterations)) / s.iterations_per_s;
    s.trees_done = static_cast<std::int64_t>(ck.state.trees.size());
    s.trees_total = my_trees;
    s.trees_running = running;
    s.clusters = ck.state.clusters.size();
    s.cases_written = cases.size();
    return s;
  };

  // Writes the cases of the clusters so far (of `extra` trees too), then the checkpoint that
  // lists them.
  std::vector<std::string> problems;
  auto checkpoint = [&](bool last) {
    Checkpoint copy;
    std::vector<TreeResult> extra;
    {
      std::lock_guard<std::mutex> lock(mu);
      copy = ck;
      if (last) extra = partial;
    }
    copy.elapsed_s = before_s + Since(t0);
    if (last) {
      copy.complete = !interrupted && all_done(copy.state, copy.elapsed_s);
    }
    if (o.write_cases) {
      Clusters all = copy.state.clusters;
      for (const auto& t : extra) all.Merge(t.clusters);
      // The case files first, so that a checkpoint never lists a case that is not there.
      std::vector<std::string> p = WriteClusterCases(spec, all, o.out, cases, last ? threads : 1, o.rank, o.ranks);
      problems.insert(problems.end(), p.begin(), p.end());
    }
    copy.cases = cases;
    WriteCheckpoint(CheckpointPath(o.out, o.rank, o.ranks), copy);
    return copy;
  };

  auto last_checkpoint = Clock::now();
  {
    std::unique_lock<std::mutex> lock(mu);
    while (!finished) {
      done_cv.wait_for(lock, std::chrono::duration<double>(o.progress_s));
      if (finished) break;
      if (o.interrupted && o.interrupted() && !interrupted) {
        interrupted = true;
        stop = true;
      }
      if (o.progress) {
        const CampaignStatus s = status();
        lock.unlock();
        o.progress(s, false);
        lock.lock();
      }
      if (Since(last_checkpoint) >= o.checkpoint_s && !finished) {
        lock.unlock();
        try {
          checkpoint(false);
        } catch (...) {
          // A checkpoint that cannot be written (a full disk, a folder made read-only): the
          // trees stop, and the error goes on once the runner has ended.
          checkpoint_error = std::current_exception();
          stop = true;
        }
        last_checkpoint = Clock::now();
        lock.lock();
        if (checkpoint_error) break;
      }
    }
  }
  runner.join();
  const double search_s = Since(t0);  // the trees' time, without the last cases' replays
  if (error) std::rethrow_exception(error);
  if (checkpoint_error) std::rethrow_exception(checkpoint_error);
  if (o.interrupted && o.interrupted()) interrupted = true;
  // Stopped (Ctrl-C, or stop_after_trees) before every tree was done.
  if (stop.load() && !all_done(ck.state, before_s + Since(t0))) interrupted = true;

  RunOutcome out;
  out.interrupted = interrupted;
  out.checkpoint = checkpoint(true);
  out.partial = partial;
  out.session_s = search_s;
  {
    std::lock_guard<std::mutex> lock(mu);
    out.status = status();
  }
  out.not_written = problems;
  if (o.progress) o.progress(out.status, true);
  return out;
}

}  // namespace mldm::search
