#include "ast/solver.h"

#include <functional>

#include "ast/cem.h"
#include "ast/mcts.h"
#include "ast/random_search.h"
#include "sim/input.h"

namespace mldm::ast {

void RegisterSolverConfig(sim::ConfigRegistry& r, SolverConfig& c, const std::string& k) {
  r.Add(k + "budget.iterations", &c.budget.iterations, 0, 1000000000,
        "stop after this many iterations (episodes); 0: no limit (all three budgets 0: 1000 iterations)");
  r.Add(k + "budget.sim_steps", &c.budget.sim_steps, 0, 1000000000,
        "stop after this many simulator steps (an iteration that steps nothing costs one); 0: no limit");
  r.Add(k + "budget.seconds", &c.budget.seconds, 0, 1e7, "stop after this wall-clock time (not repeatable); 0: no limit");
  r.Add(k + "top_k", &c.top_k, 1, 1000000, "failures kept, the most likely distinct ones");
  r.Add(k + "max_steps", &c.max_steps, 1, 1000000000, "an episode still running after this many steps ends as a miss");
  r.Add(k + "reward.alpha", &c.reward.alpha, 0, 1e12, "penalty of an episode that ends without a failure");
  r.Add(k + "reward.beta", &c.reward.beta, 0, 1e12, "penalty per unit of distance to failure at the end of a miss");
  r.Add(k + "reward.shaping", &c.reward.shaping, 0, 1e12, "weight of the shaping potential -distance (0: off)");
  r.Add(k + "reward.gamma", &c.reward.gamma, 0, 1, "discount of the shaping potential (below 1 it can change which failure is best)");
  r.Add(k + "mcts.k", &c.mcts.k, 1e-6, 1e6, "progressive widening: ceil(k N^alpha) children after N visits");
  r.Add(k + "mcts.alpha", &c.mcts.alpha, 0, 1, "progressive widening exponent");
  r.Add(k + "mcts.c", &c.mcts.c, 0, 1e12, "UCB1 exploration constant (reward units; dimensionless when Q is normalized)");
  r.Add(k + "mcts.normalize", &c.mcts.normalize, {"none", "tree", "siblings"},
        "Q in UCB1 rescaled to [0, 1]: not (none), by the returns seen in the tree, or by the siblings' Q");
  r.Add(k + "mcts.max_depth", &c.mcts.max_depth, 1, 1000000, "tree depth; rollouts continue below it");
  r.Add(k + "mcts.max_snapshots", &c.mcts.max_snapshots, 0, 1000000000, "memory cap: nodes that store a snapshot (beyond: replay)");
  r.Add(k + "mcts.max_snapshot_mb", &c.mcts.max_snapshot_mb, 0.0, 1e7,
        "memory cap: megabytes of snapshots, for all of a process's trees together (beyond: replay; 0: no byte cap)");
  r.Add(k + "mcts.snapshot_every", &c.mcts.snapshot_every, 1, 1000000,
        "sparse snapshots: only nodes at depths that are multiples of this keep one (the others: replay)");
  r.Add(k + "cem.population", &c.cem.population, 2, 10000000, "episodes per generation");
  r.Add(k + "cem.elite_fraction", &c.cem.elite_fraction, 1e-6, 1, "share of a generation the proposal is fitted to");
  r.Add(k + "cem.smoothing", &c.cem.smoothing, 0.01, 1, "weight of the new fit against the old proposal");
  r.Add(k + "cem.min_stddev", &c.cem.min_stddev, 1e-6, 1000, "floor of proposal standard deviations, times the nominal");
  r.Add(k + "cem.per_step", &c.cem.per_step, "a proposal per step instead of one shared by all steps");
}

void SolverConfig::Validate() const {
  // Every range is the registry's: loading this configuration's own values through it checks
  // them against the one declaration.
  SolverConfig copy = *this;
  sim::ConfigRegistry registry;
  RegisterSolverConfig(registry, copy, "");
  registry.Load(registry.ToJson(), "ast");
}

namespace {

class FunctionSolver : public Solver {
 public:
  using Run = std::function<SolverResult(Simulation&, const SolverConfig&)>;
  FunctionSolver(std::string name, const SolverConfig& config, Run run)
      : name_(std::move(name)), config_(config), run_(std::move(run)) {}
  std::string Name() const override { return name_; }
  SolverResult Solve(Simulation& sim) override { return run_(sim, config_); }

 private:
  std::string name_;
  SolverConfig config_;
  Run run_;
};

}  // namespace

const std::vector<std::string>& SolverNames() {
  static const std::vector<std::string> names = {"mcts", "random", "cem"};
  return names;
}

std::unique_ptr<Solver> MakeSolver(const std::string& name, const SolverConfig& config) {
  config.Validate();
  FunctionSolver::Run run;
  if (name == "mcts") run = RunMcts;
  else if (name == "random") run = RunRandomSearch;
  else if (name == "cem") run = [](Simulation& sim, const SolverConfig& c) { return RunCem(sim, c); };
  else throw sim::InputError("ast", "solver", name, "must be one of mcts, random, cem");
  return std::make_unique<FunctionSolver>(name, config, std::move(run));
}

nlohmann::json ToJson(const SolverResult& result) {
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& t : result.failures) failures.push_back(TraceToJson(t));
  const Stats& s = result.stats;
  nlohmann::json best = nlohmann::json::array();
  for (const auto& p : s.best_over_time) best.push_back({p.sim_steps, p.log_likelihood});
  return {{"failures", failures},
          {"stats",
           {{"iterations", s.iterations},
            {"sim_steps", s.sim_steps},
            {"replay_steps", s.replay_steps},
            {"terminal_revisits", s.terminal_revisits},
            {"failures_by_kind", s.failures_by_kind},
            {"best_over_time", best},
            {"tree_nodes", s.tree_nodes},
            {"stored_snapshots", s.stored_snapshots},
            {"stored_snapshot_bytes", s.stored_snapshot_bytes},
            {"wall_seconds", s.wall_seconds}}}};
}

}  // namespace mldm::ast
