// The search-quality benchmark (issue 18; docs/AST.md "Which solver when", docs/PERFORMANCE.md):
// every solver on systems whose most likely failure is known exactly (bench/search_quality_systems.h
// derives each optimum), at equal simulator-step budgets over many seeds, and the robot on the
// cave, whose reference is the best failure of runs ten times longer. Prints a Markdown table:
// the mean gap to the optimum of each solver's most likely failure, its spread, the seeds that
// found a failure at all, and the time per seed.
//
//   build/bench/mldm-search-quality [--seeds N] [--steps 10000,100000] [--systems walk1d,ring2d,...]
//       [--solver "mcts ast.mcts.c=0.5" ...] [--robot-steps N] [--threads T]
//
// A --solver is a solver name and ast.* key=value settings, separated by spaces (repeatable;
// default: mcts, random and cem with their defaults). Results do not depend on --threads: every
// run is its own seed's, and only the times do.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ast/solver.h"
#include "ast/walk1d.h"
#include "bench/search_quality_systems.h"
#include "search/configuration.h"
#include "search/system_factory.h"
#include "sim/scenario.h"

namespace {

using namespace mldm;

struct SolverSpec {
  std::string label;  // as given
  std::string name;
  std::vector<std::string> sets;
};

struct SystemCase {
  std::string name;
  std::function<std::unique_ptr<ast::Simulation>()> make;
  double optimum = NAN;  // NaN: none known (the robot: from the reference runs)
  std::vector<std::string> sets;  // ast.* settings every solver gets on this system
  bool robot = false;
};

struct Run {
  std::size_t system = 0, solver = 0;
  int steps = 0;
  std::uint64_t seed = 1;
  bool found = false;
  double best = NAN;
  double seconds = 0.0;
};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

SolverSpec ParseSolver(const std::string& text) {
  const std::vector<std::string> words = Split(text, ' ');
  if (words.empty()) throw std::runtime_error("empty --solver");
  return {text, words[0], {words.begin() + 1, words.end()}};
}

Run Solve(const SystemCase& system, const SolverSpec& solver, int steps, std::uint64_t seed) {
  ast::SolverConfig config;
  sim::ConfigRegistry registry;
  ast::RegisterSolverConfig(registry, config);
  for (const auto& s : system.sets) registry.Set(s);
  for (const auto& s : solver.sets) registry.Set(s);
  config.seed = seed;
  config.budget.iterations = 0;
  config.budget.sim_steps = steps;
  config.top_k = 1;
  std::unique_ptr<ast::Simulation> sim = system.make();
  const ast::SolverResult r = ast::MakeSolver(solver.name, config)->Solve(*sim);
  Run run;
  run.steps = steps;
  run.seed = seed;
  run.found = !r.failures.empty();
  if (run.found) run.best = r.failures.front().log_likelihood;
  run.seconds = r.stats.wall_seconds;
  return run;
}

// Runs every task on `threads` threads; the results are in task order whatever the threads.
void RunAll(std::vector<Run>& runs, const std::vector<SystemCase>& systems, const std::vector<SolverSpec>& solvers,
            int threads) {
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  auto work = [&] {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      Run& r = runs[i];
      const Run done = Solve(systems[r.system], solvers[r.solver], r.steps, r.seed);
      std::lock_guard<std::mutex> lock(mutex);
      r.found = done.found;
      r.best = done.best;
      r.seconds = done.seconds;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
}

std::string Format(double v, const char* fmt = "%.2f") {
  char text[64];
  std::snprintf(text, sizeof text, fmt, v);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10, threads = 2, robot_steps = 4000;
  std::vector<int> budgets = {10000, 100000};
  std::vector<std::string> only;
  std::vector<SolverSpec> solvers;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: a value is missing\n", a.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--seeds") seeds = std::atoi(v.c_str());
    else if (a == "--threads") threads = std::atoi(v.c_str());
    else if (a == "--robot-steps") robot_steps = std::atoi(v.c_str());
    else if (a == "--steps") {
      budgets.clear();
      for (const auto& s : Split(v, ',')) budgets.push_back(std::atoi(s.c_str()));
    } else if (a == "--systems") only = Split(v, ',');
    else if (a == "--solver") solvers.push_back(ParseSolver(v));
    else {
      std::fprintf(stderr,
                   "usage: %s [--seeds N] [--steps A,B] [--systems walk1d,ring2d,needle,lock100,drift100,cave] "
                   "[--solver \"NAME key=value ...\"] [--robot-steps N] [--threads T]\n",
                   argv[0]);
      return 2;
    }
  }
  if (solvers.empty())
    for (const char* n : {"mcts", "random", "cem"}) solvers.push_back(ParseSolver(n));

  std::vector<SystemCase> systems;
  auto wanted = [&](const std::string& n) { return only.empty() || std::find(only.begin(), only.end(), n) != only.end(); };
  if (wanted("walk1d"))
    systems.push_back({"walk1d", [] { return std::make_unique<ast::Walk1d>(); }, -(7 * bench::kModeCost + 100.0 / 14.0), {}});
  if (wanted("ring2d"))
    systems.push_back({"ring2d", [] { return std::make_unique<bench::Ring2d>(9.0, 12); }, bench::Ring2d::Optimum(9.0, 12), {}});
  if (wanted("needle"))
    systems.push_back({"needle", [] { return std::make_unique<bench::Lock>(8, 1.0); }, bench::Lock::Optimum(8, 1.0), {}});
  if (wanted("lock100"))
    systems.push_back({"lock100", [] { return std::make_unique<bench::Lock>(100, 0.0); }, bench::Lock::Optimum(100, 0.0), {}});
  if (wanted("drift100"))
    systems.push_back({"drift100", [] { return std::make_unique<bench::Drift>(100, 30.0); }, bench::Drift::Optimum(100, 30.0), {}});
  std::shared_ptr<search::SystemFactory> cave;
  if (wanted("cave")) {
    // As `make run` builds it: MLDM on the cave, the stuck window at 40 s.
    Configuration config;
    config.registry.Set("planner.kind=mldm");
    config.Load("", {"stress.stuck_window_s=40"});
    const sim::ScenarioSpec scenario = sim::LoadScenario("cave");
    cave = std::make_shared<search::SystemFactory>(search::RobotSpecOf(scenario.source, config), "search-quality");
    systems.push_back({"cave", [cave] { return std::unique_ptr<ast::Simulation>(cave->Make()); }, NAN, {}, true});
  }

  // The runs: every system x solver x budget x seed; the robot at its own budget, and its
  // reference, each solver once (seed 1000) at ten times that.
  std::vector<Run> runs, reference;
  for (std::size_t s = 0; s < systems.size(); ++s) {
    const std::vector<int> b = systems[s].robot ? std::vector<int>{robot_steps} : budgets;
    for (std::size_t v = 0; v < solvers.size(); ++v)
      for (int steps : b)
        for (int seed = 1; seed <= seeds; ++seed) runs.push_back({s, v, steps, static_cast<std::uint64_t>(seed)});
    if (systems[s].robot)
      for (std::size_t v = 0; v < solvers.size(); ++v) reference.push_back({s, v, 10 * robot_steps, 1000});
  }
  runs.insert(runs.end(), reference.begin(), reference.end());
  RunAll(runs, systems, solvers, threads);
  std::map<std::size_t, double> optimum;
  std::map<std::size_t, std::string> reference_by;
  for (std::size_t s = 0; s < systems.size(); ++s) optimum[s] = systems[s].optimum;
  for (std::size_t i = runs.size() - reference.size(); i < runs.size(); ++i) {
    const Run& r = runs[i];
    if (r.found && (std::isnan(optimum[r.system]) || r.best > optimum[r.system])) {
      optimum[r.system] = r.best;
      reference_by[r.system] = solvers[r.solver].label;
    }
  }
  runs.resize(runs.size() - reference.size());

  std::printf("| system | optimum | solver | steps | mean gap | sd | [min, max] | failures found | best | s per seed |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::map<std::tuple<std::size_t, std::size_t, int>, std::vector<const Run*>> groups;
  for (const Run& r : runs) groups[{r.system, r.solver, r.steps}].push_back(&r);
  for (const auto& [key, group] : groups) {
    const auto [s, v, steps] = key;
    std::vector<double> gaps;
    double seconds = 0.0, best = -INFINITY;
    for (const Run* r : group) {
      seconds += r->seconds;
      if (r->found) gaps.push_back(optimum[s] - r->best);
      if (r->found) best = std::max(best, r->best);
    }
    std::string opt = std::isnan(optimum[s]) ? "none found" : Format(optimum[s], "%.3f");
    if (systems[s].robot && !std::isnan(optimum[s])) opt += " (best of 10x: " + reference_by[s] + ")";
    std::string mean = "", sd = "", range = "";
    if (!gaps.empty() && !std::isnan(optimum[s])) {
      double sum = 0.0;
      for (double g : gaps) sum += g;
      const double n = static_cast<double>(gaps.size());
      const double m = sum / n;
      double sq = 0.0;
      for (double g : gaps) sq += (g - m) * (g - m);
      mean = Format(m);
      sd = gaps.size() > 1 ? Format(std::sqrt(sq / (n - 1.0))) : "";
      // Appended, not "[" + ...: GCC 12 warns falsely (-Wrestrict) on a literal's operator+.
      range = std::string("[").append(Format(*std::min_element(gaps.begin(), gaps.end()))).append(", ");
      range.append(Format(*std::max_element(gaps.begin(), gaps.end()))).append("]");
    }
    std::printf("| %s | %s | %s | %d | %s | %s | %s | %zu/%zu | %s | %s |\n", systems[s].name.c_str(), opt.c_str(),
                solvers[v].label.c_str(), steps, mean.c_str(), sd.c_str(), range.c_str(), gaps.size(), group.size(),
                std::isinf(best) ? "" : Format(best).c_str(), Format(seconds / static_cast<double>(group.size()), "%.3f").c_str());
  }
  return 0;
}
