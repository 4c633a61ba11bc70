#include "ast/estimate.h"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <tbb/task_arena.h>

#include "ast/estimation.h"
#include "sim/input.h"
#include "sim/stats.h"

namespace mldm::ast {

void EstimateConfig::Validate() const {
  auto bad = [](const std::string& field, const std::string& value, const std::string& why) {
    throw sim::InputError("estimate", field, value, why);
  };
  if (method != "mc" && method != "is" && method != "ams") bad("method", method, "expected mc, is or ams");
  if (budget.sim_steps < 1) bad("budget.sim_steps", std::to_string(budget.sim_steps), "must be at least 1 simulator step");
  if (threads < 0) bad("threads", std::to_string(threads), "must be >= 0");
  if (max_steps < 1) bad("max_steps", std::to_string(max_steps), "must be >= 1");
  if (!(level > 0.0 && level < 1.0)) bad("level", std::to_string(level), "must be in (0, 1)");
  if (ce_population < 2) bad("ce_population", std::to_string(ce_population), "must be >= 2");
  if (!(ce_elite > 0.0 && ce_elite < 1.0)) bad("ce_elite", std::to_string(ce_elite), "must be in (0, 1)");
  if (ce_iterations < 1) bad("ce_iterations", std::to_string(ce_iterations), "must be >= 1");
  if (!(ce_budget_share > 0.0 && ce_budget_share < 1.0)) bad("ce_budget_share", std::to_string(ce_budget_share), "must be in (0, 1)");
  if (mixture < 1) bad("mixture", std::to_string(mixture), "must be >= 1");
  if (!(defensive >= 0.0 && defensive < 1.0)) bad("defensive", std::to_string(defensive), "must be in [0, 1)");
  if (!(min_stddev > 0.0)) bad("min_stddev", std::to_string(min_stddev), "must be > 0");
  if (ams_particles < 2) bad("ams_particles", std::to_string(ams_particles), "must be >= 2");
  if (ams_snapshot_every < 1) bad("ams_snapshot_every", std::to_string(ams_snapshot_every), "must be >= 1");
  if (ams_runs < 0) bad("ams_runs", std::to_string(ams_runs), "must be >= 0 (0: from a pilot)");
  if (ams_bootstrap < 100) bad("ams_bootstrap", std::to_string(ams_bootstrap), "must be >= 100 resamples");
  if (ams_max_iterations < 1) bad("ams_max_iterations", std::to_string(ams_max_iterations), "must be >= 1");
}

BinomialInterval ClopperPearson(std::int64_t k, std::int64_t n, double level) {
  BinomialInterval r;
  if (n <= 0) return r;
  const double a = 1.0 - level;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  // The beta quantiles at the ends have closed forms: B(1 - a/2; 1, n) and B(a/2; n, 1).
  r.lo = k == 0 ? 0.0 : k == n ? std::pow(a / 2.0, 1.0 / dn) : sim::InverseRegularizedIncompleteBeta(dk, dn - dk + 1.0, a / 2.0);
  r.hi = k == n ? 1.0 : k == 0 ? 1.0 - std::pow(a / 2.0, 1.0 / dn) : sim::InverseRegularizedIncompleteBeta(dk + 1.0, dn - dk, 1.0 - a / 2.0);
  return r;
}

Estimate EstimateFailureProbability(const SimulationFactory& factory, const EstimateConfig& config, const EstimateHooks& hooks) {
  return EstimateFailureProbability(SimulationFactories{factory}, config, hooks);
}

Estimate EstimateFailureProbability(const SimulationFactories& systems, const EstimateConfig& config, const EstimateHooks& hooks) {
  config.Validate();
  if (systems.empty()) throw std::invalid_argument("EstimateFailureProbability: no system");
  std::vector<ast::Disturbance> nominal;
  std::vector<std::string> kinds;
  for (std::size_t l = 0; l < systems.size(); ++l) {
    std::unique_ptr<ast::Simulation> probe = systems[l]();
    if (config.method == "is" && !probe->AcceptsProposal())
      throw sim::InputError("estimate", "method", "is", "the system does not sample under proposals");
    // One estimate is over systems of one kind: the same disturbances and failure kinds.
    const std::vector<ast::Disturbance> d = probe->Disturbances();
    const std::vector<std::string> k = probe->EventKinds();
    if (l == 0) {
      nominal = d;
      kinds = k;
    } else if (k != kinds || d.size() != nominal.size()) {
      throw std::invalid_argument("EstimateFailureProbability: system " + std::to_string(l) +
                                  " has other disturbances or failure kinds than system 0");
    }
  }
  tbb::task_arena arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic);
  estimation::Workers workers(systems, config.reset_seed);
  estimation::Runner runner(arena, hooks, config.budget.sim_steps);
  if (config.method == "mc") return estimation::MonteCarlo(workers, runner, config, nominal, kinds);
  if (config.method == "is") return estimation::ImportanceSampling(workers, runner, config, nominal, kinds);
  return estimation::Splitting(workers, runner, config, kinds);
}

nlohmann::json ToJson(const Estimate& e) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json kinds = nlohmann::json::object();
  for (const auto& [k, v] : e.by_kind) {
    kinds[k] = {{"p", num(v.p)}, {"ci_low", num(v.ci_low)}, {"ci_high", num(v.ci_high)}, {"failures", v.failures}};
    if (e.method == "ams") {
      kinds[k]["run_rel_sd"] = num(v.run_rel_sd);
      kinds[k]["ideal_run_rel_sd"] = num(v.ideal_run_rel_sd);
    }
  }
  nlohmann::json systems = nlohmann::json::array();
  for (std::size_t l = 0; l < e.p_by_system.size(); ++l)
    systems.push_back({{"starts", e.starts_by_system[l]}, {"p", num(e.p_by_system[l])}});
  nlohmann::json j = {{"method", e.method},        {"p", num(e.p)},           {"std_error", num(e.std_error)},
                      {"ci_low", num(e.ci_low)},   {"ci_high", num(e.ci_high)}, {"rel_error", num(e.rel_error)},
                      {"sim_steps", e.sim_steps},  {"episodes", e.episodes},  {"runs", e.runs},
                      {"failures", e.failures},
                      {"by_kind", kinds},          {"by_system", systems},    {"probability_of", e.probability_of},
                      {"interrupted", e.interrupted}, {"warnings", e.warnings}};
  if (e.method == "is")
    j["importance"] = {{"ess", num(e.ess)}, {"max_weight_share", num(e.max_weight_share)}, {"weight_cv", num(e.weight_cv)},
                       {"ce_fits", e.ce_fits}, {"fit_steps", e.fit_steps}};
  if (e.method == "ams")
    j["splitting"] = {{"runs", e.runs},           {"mean_levels", num(e.levels)},   {"pilot_runs", e.pilot_runs},
                      {"pilot_steps", e.pilot_steps}, {"extinct_runs", e.extinct_runs}, {"run_rel_sd", num(e.run_rel_sd)},
                      {"ideal_run_rel_sd", num(e.ideal_run_rel_sd)}, {"interval", "bootstrap-t over runs"}};
  return j;
}

}  // namespace mldm::ast
