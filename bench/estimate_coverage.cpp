// The coverage study of the failure-probability estimators (docs/ESTIMATE.md): hundreds of
// estimates, each with its own seed, on systems whose probability is known exactly (walk1d,
// and ast/exact_systems.h's tied Ladder and ReturningWalk), and for each method the mean, the
// relative RMSE, the mean reported relative error, and how often the 95% interval covered the
// exact value. For splitting, also how often a Student-t interval over the same runs would have.
//
//   build/bench/mldm-estimate-coverage [--repeat N] [--threads T]
//
// Prints a Markdown table. Not a test: its figures are measured, with the spread any finite
// study has (a coverage of 0.95 over 200 estimates has a standard error of 0.015).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ast/exact_systems.h"
#include "ast/walk1d.h"
#include "ast/estimate.h"
#include "sim/stats.h"

namespace {

using mldm::ast::Estimate;
using mldm::ast::EstimateConfig;
using mldm::ast::SimulationFactory;

struct Case {
  std::string system;
  double exact;
  SimulationFactory factory;
  std::string method;
  std::int64_t budget;
  int runs;  // ams: fixed runs (0: from the budget, after a pilot)
};

}  // namespace

int main(int argc, char** argv) {
  int repeat = 200, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--repeat") repeat = std::atoi(argv[i + 1]);
    else if (a == "--threads") threads = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--repeat N] [--threads T]\n", argv[0]);
      return 2;
    }
  }
  if (repeat < 2) {
    std::fprintf(stderr, "--repeat must be at least 2\n");
    return 2;
  }
  auto walk = [](double threshold) -> SimulationFactory {
    mldm::ast::Walk1dParams p;
    p.threshold = threshold;
    return [p] { return std::make_unique<mldm::ast::Walk1d>(p); };
  };
  const double cut = mldm::sim::NormalQuantile(0.9);
  const SimulationFactory ladder = [cut] { return std::make_unique<mldm::ast::Ladder>(10, 30, cut); };
  const SimulationFactory returning = [] { return std::make_unique<mldm::ast::ReturningWalk>(14.0, 30); };
  const double p_walk = mldm::ast::Walk1dExactFailureProbability(0, 20, 30, 1, 200);
  const double p_ladder = mldm::ast::Ladder::Exact(10, 30, cut);
  const double p_return = mldm::ast::Walk1dExactFailureProbability(0, 14, 30, 1, 200);
  const std::vector<Case> cases = {
      {"walk1d, threshold 20", p_walk, walk(20), "mc", 2600000, 0},
      {"walk1d, threshold 20", p_walk, walk(20), "is", 30000, 0},
      {"walk1d, threshold 20", p_walk, walk(20), "ams", 120000, 0},
      {"walk1d, threshold 20", p_walk, walk(20), "ams", 1, 5},
      {"walk1d, threshold 20", p_walk, walk(20), "ams", 1, 20},
      {"ladder, 10 climbs in 30 steps at q = 0.1 (tied)", p_ladder, ladder, "mc", 2000000, 0},
      {"ladder, 10 climbs in 30 steps at q = 0.1 (tied)", p_ladder, ladder, "is", 60000, 0},
      {"ladder, 10 climbs in 30 steps at q = 0.1 (tied)", p_ladder, ladder, "ams", 1, 5},
      {"ladder, 10 climbs in 30 steps at q = 0.1 (tied)", p_ladder, ladder, "ams", 1, 20},
      {"returning walk, threshold 14 (rising distance)", p_return, returning, "mc", 300000, 0},
      {"returning walk, threshold 14 (rising distance)", p_return, returning, "ams", 1, 5},
      {"returning walk, threshold 14 (rising distance)", p_return, returning, "ams", 1, 20},
  };
  std::printf("| system | exact p | method | budget | estimates | mean p / exact | relative RMSE | mean reported relative error | "
              "95%% interval covered | Student-t over runs covered |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    double sum = 0.0, se2 = 0.0, rel = 0.0, steps = 0.0;
    int covered = 0, t_covered = 0;
    for (int r = 0; r < repeat; ++r) {
      EstimateConfig config;
      config.method = c.method;
      config.budget.sim_steps = c.budget;
      config.ams_runs = c.runs;
      config.threads = threads;
      config.seed = 1000 + static_cast<std::uint64_t>(r);
      const Estimate e = mldm::ast::EstimateFailureProbability(c.factory, config);
      sum += e.p;
      se2 += (e.p - c.exact) * (e.p - c.exact);
      rel += std::isfinite(e.rel_error) ? e.rel_error : 0.0;
      steps += static_cast<double>(e.sim_steps);
      covered += e.ci_low <= c.exact && c.exact <= e.ci_high;
      if (c.method == "ams" && e.runs > 1) {
        const double t = mldm::sim::StudentTQuantile(0.975, static_cast<double>(e.runs - 1));
        t_covered += std::fabs(e.p - c.exact) <= t * e.std_error;
      }
    }
    const double n = repeat;
    char budget[64];
    if (c.runs > 0) std::snprintf(budget, sizeof budget, "%d runs (%.0f steps)", c.runs, steps / n);
    else std::snprintf(budget, sizeof budget, "%lld steps", static_cast<long long>(c.budget));
    char t_cov[32] = "";
    if (c.method == "ams") std::snprintf(t_cov, sizeof t_cov, "%.3f", t_covered / n);
    std::printf("| %s | %.4g | %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %s |\n", c.system.c_str(), c.exact, c.method.c_str(), budget,
                repeat, sum / n / c.exact, std::sqrt(se2 / n) / c.exact, rel / n, covered / n, t_cov);
    std::fflush(stdout);
  }
  return 0;
}
