#include "app/stress.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "ast/solver.h"
#include "ast/walk1d.h"
#include "search/campaign.h"
#include "search/case.h"
#include "search/configuration.h"
#include "search/picture.h"
#include "search/robot_system.h"
#include "search/walk1d_system.h"
#include "sim/chart.h"
#include "sim/input.h"
#include "sim/scenario.h"
#include "sim/stats.h"

namespace mldm {

namespace {

std::int64_t TotalFailures(const ast::Stats& s) { return TotalCount(s.failures_by_kind); }

// The progress report on stderr: on a terminal one line rewritten in place five times a
// second, otherwise a plain line every ten seconds; and a last line at the end.
class ProgressReport {
 public:
  ProgressReport(std::string label, const ast::Budget& budget)
      : label_(std::move(label)), budget_(budget), start_(std::chrono::steady_clock::now()) {}

  // The solver's monitor: reports now and then, and says whether to go on.
  bool operator()(const ast::Stats& s) {
    if (line_.Due()) Print(s, false);
    return !g_interrupted.load(std::memory_order_relaxed);
  }

  void Finish(const ast::Stats& s) { Print(s, true); }

 private:
  void Print(const ast::Stats& s, bool last) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double done = 0.0;  // the share of the budget spent: the limit nearest to being reached
    if (budget_.iterations > 0) done = std::max(done, static_cast<double>(s.iterations) / budget_.iterations);
    if (budget_.sim_steps > 0) done = std::max(done, static_cast<double>(s.sim_steps) / budget_.sim_steps);
    if (budget_.seconds > 0) done = std::max(done, elapsed / budget_.seconds);
    char line[512];
    std::snprintf(line, sizeof line, "%s: %.1f s, %3.0f%% of the budget, %lld iterations, %lld steps, %lld failures%s%s%s%s",
                  label_.c_str(), elapsed, 100.0 * std::min(done, 1.0), static_cast<long long>(s.iterations),
                  static_cast<long long>(s.sim_steps), static_cast<long long>(TotalFailures(s)),
                  s.failures_by_kind.empty() ? "" : (" (" + KindCounts(s.failures_by_kind) + ")").c_str(),
                  s.best_over_time.empty() ? "" : ", best log-likelihood ",
                  s.best_over_time.empty() ? "" : FormatLl(s.best_over_time.back().log_likelihood).c_str(),
                  last && g_interrupted.load() ? ", interrupted" : "");
    line_.Print(line, last);
  }

  std::string label_;
  ast::Budget budget_;
  std::chrono::steady_clock::time_point start_;
  StatusLine line_;
};

void CheckBudgetArgs(const StressArgs& a) {
  if (a.iterations < 0 || a.iterations > 1000000000)
    throw sim::InputError("--iterations", "", std::to_string(a.iterations), "must be in [1, 1e9]");
  if (a.steps < 0 || a.steps > 1000000000) throw sim::InputError("--steps", "", std::to_string(a.steps), "must be in [1, 1e9]");
  if (!std::isfinite(a.seconds) || a.seconds < 0 || a.seconds > 1e7)
    throw sim::InputError("--seconds", "", std::to_string(a.seconds), "must be a time in (0, 1e7] seconds");
}

}  // namespace

search::SystemSpec SystemSpecOf(const SystemArgs& args, std::string* label) {
  Setup s = MakeSetup(args);
  if (label) *label = s.label;
  return s.spec;
}

// The search itself, once the solver is chosen.
static int StressWith(const StressArgs& a, Setup& setup);

int Stress(const StressArgs& a) {
  CheckBudgetArgs(a);
  if (a.out.empty()) throw sim::InputError("--out", "", "", "give an output directory");
  Setup setup = MakeSetup(a);
  ast::SolverConfig& config = setup.solver;
  if (a.iterations > 0 || a.seconds > 0 || a.steps > 0) {
    config.budget.iterations = static_cast<int>(a.iterations);
    config.budget.sim_steps = static_cast<int>(a.steps);
    config.budget.seconds = a.seconds;
  }
  config.seed = a.seed;
  config.reset_seed = a.reset_seed;
  StressArgs chosen = a;
  if (chosen.solver.empty()) {
    chosen.solver = DefaultStressSolver(setup.spec.kind);
    // A default the system cannot run (a plugin naming cem for a system without proposals) is
    // not the user's error: MCTS runs on every system.
    if (chosen.solver == "cem" && !search::MakeSystem(setup.spec, "stress")->AcceptsProposal()) chosen.solver = "mcts";
  }
  return StressWith(chosen, setup);
}

static int StressWith(const StressArgs& a, Setup& setup) {
  ast::SolverConfig& config = setup.solver;
  std::unique_ptr<ast::Solver> solver = ast::MakeSolver(a.solver, config);  // validates
  std::unique_ptr<search::System> system = search::MakeSystem(setup.spec, "stress");
  if (a.solver == "cem" && !system->AcceptsProposal())
    throw sim::InputError("--solver", "", "cem", "the system does not sample under proposals");
  sim::PrepareOutputDirectory(a.out, "--out");

  InterruptGuard guard;
  const std::string label = setup.label + ", " + a.solver;
  ProgressReport report(label, config.budget);
  config.monitor = [&report](const ast::Stats& s) { return report(s); };
  solver = ast::MakeSolver(a.solver, config);
  const ast::SolverResult result = solver->Solve(*system);
  report.Finish(result.stats);
  const bool interrupted = g_interrupted.load();

  // One case per failure kept, best first; each replayed for its time, place and fingerprint.
  const nlohmann::json parameters = search::SolverParametersJson(setup.solver);
  std::vector<std::string> paths;
  nlohmann::json top = nlohmann::json::array();
  int not_reproducible = 0;
  for (std::size_t i = 0; i < result.failures.size(); ++i) {
    const ast::Trace& trace = result.failures[i];
    search::Case c;
    try {
      c = search::CaseFromTrace(*system, setup.spec, trace);
    } catch (const std::runtime_error& e) {
      std::cerr << "mldm-ast: warning: failure " << i + 1 << " not written: " << e.what() << '\n';
      ++not_reproducible;
      continue;
    }
    c.solver = a.solver;
    c.solver_seed = a.seed;
    c.rank = static_cast<int>(i + 1);
    c.solver_parameters = parameters;
    char name[64];
    std::snprintf(name, sizeof name, "case-%03zu-", i + 1);
    const std::string path = (std::filesystem::path(a.out) / (name + sim::FileSafe(trace.event_kind) + ".json")).string();
    search::WriteCase(path, c);
    paths.push_back(path);
    top.push_back({{"case", path}, {"rank", c.rank}, {"event", trace.event_kind}, {"step", trace.EventStep()},
                   {"time_s", c.event.time_s}, {"x", c.event.x}, {"y", c.event.y},
                   {"log_likelihood", trace.log_likelihood}, {"fingerprint", search::FingerprintHex(c.fingerprint)}});
  }
  // Case files of an earlier run in the same directory that this run did not write again.
  static const std::regex case_name(R"(case-[0-9]{3,}-[A-Za-z0-9_-]+\.json)");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(a.out, ec)) {
    const std::string file = entry.path().filename().string();
    if (!std::regex_match(file, case_name)) continue;
    if (std::find_if(paths.begin(), paths.end(), [&](const std::string& p) {
          return std::filesystem::path(p).filename() == entry.path().filename();
        }) == paths.end())
      std::filesystem::remove(entry.path(), ec);
  }

  const ast::Stats& s = result.stats;
  nlohmann::json best_over_time = nlohmann::json::array();
  for (const auto& p : s.best_over_time) best_over_time.push_back({p.sim_steps, p.log_likelihood});
  nlohmann::json summary = {{"format", "mldm-ast/stress-summary@1"},
                            {"system", setup.spec.kind},
                            {"solver", a.solver},
                            {"seed", a.seed},
                            {"reset_seed", a.reset_seed},
                            {"complete", !interrupted},
                            {"failures", TotalFailures(s)},
                            {"failures_by_kind", s.failures_by_kind},
                            {"best_log_likelihood", nullptr},
                            {"iterations", s.iterations},
                            {"sim_steps", s.sim_steps},
                            {"replay_steps", s.replay_steps},
                            {"terminal_revisits", s.terminal_revisits},
                            {"stored_snapshots", s.stored_snapshots},
                            {"stored_snapshot_bytes", s.stored_snapshot_bytes},
                            {"tree_nodes", s.tree_nodes},
                            {"wall_seconds", s.wall_seconds},
                            {"best_over_time", best_over_time},
                            {"cases", paths},
                            {"top", top},
                            {"not_reproducible", not_reproducible},
                            {"parameters", parameters}};
  if (!result.failures.empty()) summary["best_log_likelihood"] = result.failures.front().log_likelihood;
  if (setup.spec.kind == "robot") {
    summary["scenario"] = a.scenario;
    summary["planner"] = setup.spec.planner;
  }
  const std::string summary_path = (std::filesystem::path(a.out) / "summary.json").string();
  sim::WriteFileAtomic(summary_path, [&](std::ostream& os) { os << summary.dump(1) << '\n'; });

  if (a.json) {
    nlohmann::json out = summary;
    out.erase("format");
    out.erase("parameters");
    out["summary"] = summary_path;
    std::cout << out.dump() << '\n';
  } else {
    std::printf("%s, seed %llu: %lld iterations, %lld simulator steps in %.2f s%s\n", label.c_str(),
                static_cast<unsigned long long>(a.seed), static_cast<long long>(s.iterations),
                static_cast<long long>(s.sim_steps), s.wall_seconds, interrupted ? " (interrupted)" : "");
    std::printf("failures: %lld%s\n", static_cast<long long>(TotalFailures(s)),
                s.failures_by_kind.empty() ? "" : (" (" + KindCounts(s.failures_by_kind) + ")").c_str());
    if (!result.failures.empty()) {
      const ast::Trace& best = result.failures.front();
      std::printf("most likely: %s at step %zu, log-likelihood %s\n", best.event_kind.c_str(), best.EventStep(),
                  FormatLl(best.log_likelihood).c_str());
    }
    std::printf("wrote %zu case%s and %s\n", paths.size(), paths.size() == 1 ? "" : "s", summary_path.c_str());
    for (const auto& p : paths) std::printf("  %s\n", p.c_str());
  }
  if (interrupted) {
    std::cerr << "mldm-ast: interrupted; the files hold what was found until then\n";
    return 130;
  }
  return not_reproducible > 0 ? 1 : 0;
}

int ReplayCaseCommand(const std::string& path, bool json) {
  const search::Case c = search::ReadCase(path);
  std::unique_ptr<search::System> system = search::MakeCaseSystem(c, path);
  const search::ReplayReport r = search::ReplayCase(*system, c);
  if (json) {
    nlohmann::json out = {{"case", path}, {"reproduced", r.Reproduced()}, {"differences", r.differences},
                          {"event", r.trace.event ? r.trace.event_kind : ""}, {"step", r.trace.actions.size()},
                          {"time_s", r.event.time_s}, {"x", r.event.x}, {"y", r.event.y},
                          {"log_likelihood", r.trace.log_likelihood}, {"fingerprint", search::FingerprintHex(r.fingerprint)}};
    std::cout << out.dump() << '\n';
  } else if (r.Reproduced()) {
    std::printf("%s: reproduced: %s at step %zu (time %g, place %g, %g), log-likelihood %s, fingerprint %s\n", path.c_str(),
                c.trace.event_kind.c_str(), c.trace.EventStep(), c.event.time_s, c.event.x, c.event.y,
                FormatLl(c.trace.log_likelihood).c_str(), search::FingerprintHex(c.fingerprint).c_str());
  } else {
    std::printf("%s: does not reproduce (%zu difference%s):\n", path.c_str(), r.differences.size(),
                r.differences.size() == 1 ? "" : "s");
    for (const auto& d : r.differences) std::printf("  %s\n", d.c_str());
  }
  return r.Reproduced() ? 0 : 1;
}

bool LooksLikeCase(const std::string& path) {
  std::ifstream in(path);
  if (!in) return false;
  const nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  return doc.is_object() && doc.contains("format") && doc["format"] == search::kCaseFormat;
}

int RenderCase(const std::string& path, const std::string& out, sim::RenderOptions options) {
  const search::Case c = search::ReadCase(path);
  std::unique_ptr<search::System> system = search::MakeCaseSystem(c, path);
  search::DrawCase(*system, c, std::filesystem::path(path).stem().string(), out, options);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int StressCompare(const CompareArgs& a) {
  if (a.out.empty()) throw sim::InputError("--out", "", "", "give the chart's file (.png or .svg)");
  if (a.steps < 100 || a.steps > 1000000000) throw sim::InputError("--steps", "", std::to_string(a.steps), "must be in [100, 1e9]");
  if (a.seeds.empty()) throw sim::InputError("--seeds", "", "", "give at least one seed");
  if (a.solvers.empty()) throw sim::InputError("--solvers", "", "", "give at least one solver");
  for (const auto& s : a.solvers) {
    const auto& names = ast::SolverNames();
    if (std::find(names.begin(), names.end(), s) == names.end()) throw sim::InputError("--solvers", "", s, "expected mcts, random or cem");
  }
  const Setup setup = MakeSetup(a);
  const search::SystemFactory factory(setup.spec, "stress-compare");  // one world for every search
  std::unique_ptr<search::System> probe = factory.Make();

  // Checkpoints: 40 log-spaced points from 100 steps to the budget, and the table's 1000, 3000,
  // 10000, 30000, ... and the budget itself.
  std::vector<std::int64_t> grid;
  const double lo = std::log(100.0), hi = std::log(static_cast<double>(a.steps));
  for (int i = 0; i <= 40; ++i) grid.push_back(static_cast<std::int64_t>(std::llround(std::exp(lo + (hi - lo) * i / 40.0))));
  std::vector<std::int64_t> table_steps;
  for (std::int64_t p = 1000; p < a.steps; p *= 10) {
    table_steps.push_back(p);
    if (3 * p < a.steps) table_steps.push_back(3 * p);
  }
  table_steps.push_back(a.steps);
  for (auto p : table_steps) grid.push_back(p);
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());

  // best[solver][seed][checkpoint]: the best failure log-likelihood within that many steps (NaN: none yet).
  const double none = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<std::vector<double>>> best(a.solvers.size());
  InterruptGuard guard;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t si = 0; si < a.solvers.size(); ++si) {
    for (std::uint64_t seed : a.seeds) {
      ast::SolverConfig config = setup.solver;
      config.budget = {0, static_cast<int>(a.steps), 0.0};
      config.seed = seed;
      config.reset_seed = a.reset_seed;
      config.monitor = [](const ast::Stats&) { return !g_interrupted.load(std::memory_order_relaxed); };
      std::unique_ptr<search::System> system = factory.Make();
      const ast::SolverResult r = ast::MakeSolver(a.solvers[si], config)->Solve(*system);
      if (g_interrupted.load()) {
        std::cerr << "mldm-ast: interrupted; nothing written\n";
        return 130;
      }
      std::vector<double> at(grid.size(), none);
      for (std::size_t g = 0; g < grid.size(); ++g)
        for (const auto& p : r.stats.best_over_time)
          if (p.sim_steps <= grid[g]) at[g] = p.log_likelihood;
      best[si].push_back(at);
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "[%.1f s] %s seed %llu: %lld steps, best %s\n", elapsed, a.solvers[si].c_str(),
                   static_cast<unsigned long long>(seed), static_cast<long long>(r.stats.sim_steps),
                   r.failures.empty() ? "none" : FormatLl(r.failures.front().log_likelihood).c_str());
    }
  }

  sim::LineChart chart;
  chart.title = setup.label + ": best failure log-likelihood, mean and range over " + std::to_string(a.seeds.size()) + " seeds";
  if (setup.spec.kind == "walk1d") chart.title = "walk1d: best log-likelihood, mean and range over " + std::to_string(a.seeds.size()) + " seeds";
  chart.x_label = "simulator steps";
  chart.y_label = "best log-likelihood";
  chart.log_x = true;
  nlohmann::json json_out = {{"system", setup.label}, {"steps", a.steps}, {"seeds", a.seeds}, {"solvers", nlohmann::json::object()}};
  std::string table = "| solver |";
  for (auto p : table_steps) table += " " + std::to_string(p) + " steps |";
  table += "\n|---|";
  for (std::size_t i = 0; i < table_steps.size(); ++i) table += "---|";
  table += "\n";
  for (std::size_t si = 0; si < a.solvers.size(); ++si) {
    sim::ChartSeries series;
    series.name = a.solvers[si];
    nlohmann::json points = nlohmann::json::array();
    table += "| " + a.solvers[si] + " |";
    for (std::size_t g = 0; g < grid.size(); ++g) {
      std::vector<double> v;
      for (const auto& run : best[si])
        if (!std::isnan(run[g])) v.push_back(run[g]);
      const bool all = v.size() == best[si].size();
      double mean = 0.0;
      for (double x : v) mean += x;
      if (!v.empty()) mean /= static_cast<double>(v.size());
      const double mn = v.empty() ? none : *std::min_element(v.begin(), v.end());
      const double mx = v.empty() ? none : *std::max_element(v.begin(), v.end());
      if (all) {  // drawn once every seed has found a failure
        series.x.push_back(static_cast<double>(grid[g]));
        series.y.push_back(mean);
        series.lo.push_back(mn);
        series.hi.push_back(mx);
      }
      if (std::find(table_steps.begin(), table_steps.end(), grid[g]) != table_steps.end()) {
        char cell[160];
        if (v.empty()) std::snprintf(cell, sizeof cell, " none |");
        else if (all) std::snprintf(cell, sizeof cell, " %.2f [%.2f, %.2f] |", mean, mn, mx);
        else std::snprintf(cell, sizeof cell, " %.2f [%.2f, %.2f], %zu of %zu seeds |", mean, mn, mx, v.size(), best[si].size());
        table += cell;
      }
      nlohmann::json per_seed = nlohmann::json::array();
      for (const auto& run : best[si]) per_seed.push_back(std::isnan(run[g]) ? nlohmann::json(nullptr) : nlohmann::json(run[g]));
      points.push_back({{"steps", grid[g]}, {"best", per_seed}, {"mean", v.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean)}});
    }
    table += "\n";
    json_out["solvers"][a.solvers[si]] = points;
    chart.series.push_back(std::move(series));
  }
  if (setup.spec.kind == "walk1d") {
    // The exact optimum: the likeliest failure crosses at the nearer threshold with equal steps.
    const ast::Walk1dParams& p = dynamic_cast<const search::Walk1dSystem&>(*probe).params();
    const double gap = p.threshold - std::fabs(p.start);
    double optimum = -INFINITY;
    for (int t = 1; t <= p.horizon; ++t) {
      const double step = gap / t;
      optimum = std::max(optimum, t * ast::NormalLogDensity(step, 0.0, p.sigma));
    }
    char title[64];
    std::snprintf(title, sizeof title, " (exact optimum %.2f)", optimum);
    chart.title += title;
    chart.series.push_back({"optimum", {static_cast<double>(grid.front()), static_cast<double>(grid.back())}, {optimum, optimum}, {}, {}});
    json_out["optimum"] = optimum;
  }
  sim::WriteChart(chart, a.out);
  if (!a.table.empty()) sim::WriteFileAtomic(a.table, [&](std::ostream& os) { os << table; });
  json_out["chart"] = a.out;
  if (a.json) std::cout << json_out.dump() << '\n';
  else std::cout << table << "wrote " << a.out << (a.table.empty() ? "" : ", " + a.table) << '\n';
  return 0;
}

}  // namespace mldm
