#include "search/campaign.h"

#include <algorithm>
#include <stdexcept>

#include "search/collector.h"
#include "sim/config.h"
#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::search {

namespace {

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
                   LiveTree* live, double snapshot_share) {
  Collector collector(system, spec.cell, tree);
  ast::SolverConfig config = spec.solver_config;
  config.seed = TreeSeed(spec.seed, tree);
  config.reset_seed = spec.reset_seed;
  const std::int64_t budget = TreeIterations(spec, tree);
  config.budget = {static_cast<int>(budget), 0, 0.0};
  config.top_k = 1;  // the collector keeps every failure; the solver's own list is not used
  config.mcts.snapshot_share = snapshot_share;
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

}  // namespace mldm::search
