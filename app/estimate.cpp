#include "app/estimate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "search/case.h"
#include "search/estimate.h"
#include "sim/chart.h"
#include "sim/input.h"
#include "sim/stats.h"

namespace mldm {

namespace {

search::EstimateConfig MakeConfig(const std::string& method, std::int64_t budget, std::uint64_t seed, std::uint64_t reset_seed,
                                  int threads, int particles, int population) {
  if (budget < 1 || budget > 100000000000LL) throw sim::InputError("--budget", "", std::to_string(budget), "must be in [1, 1e11] simulator steps");
  if (threads < 0 || threads > 4096) throw sim::InputError("--threads", "", std::to_string(threads), "must be in [0, 4096]");
  if (particles < 2 || particles > 1000000) throw sim::InputError("--particles", "", std::to_string(particles), "must be in [2, 1e6]");
  if (population < 2 || population > 10000000) throw sim::InputError("--population", "", std::to_string(population), "must be in [2, 1e7]");
  search::EstimateConfig c;
  c.method = method;
  c.budget_steps = budget;
  c.seed = seed;
  c.reset_seed = reset_seed;
  c.threads = threads;
  c.ams_particles = particles;
  c.ce_population = population;
  c.Validate();
  return c;
}

search::SimulationFactory FactoryOf(const search::SystemSpec& spec) {
  search::MakeSystem(spec, "estimate");  // checks the spec once, with its errors
  return [spec]() -> std::unique_ptr<ast::Simulation> { return search::MakeSystem(spec, "estimate"); };
}

std::string Fmt(double v) {
  char b[32];
  if (!std::isfinite(v)) return "inf";
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

void PrintEstimate(const std::string& label, const search::Estimate& e, double seconds) {
  std::printf("%s, %s: p = %s, %s%% interval [%s, %s], relative error %s, %lld simulator steps (%.2f s)\n", label.c_str(),
              e.method.c_str(), Fmt(e.p).c_str(), "95", Fmt(e.ci_low).c_str(), Fmt(e.ci_high).c_str(), Fmt(e.rel_error).c_str(),
              static_cast<long long>(e.sim_steps), seconds);
  for (const auto& [kind, k] : e.by_kind)
    std::printf("  %-12s p = %s [%s, %s], %lld failing\n", kind.c_str(), Fmt(k.p).c_str(), Fmt(k.ci_low).c_str(), Fmt(k.ci_high).c_str(),
                static_cast<long long>(k.failures));
  if (e.method == "is")
    std::printf("  importance sampling: %d cross-entropy fits (%lld steps), effective sample size %s, largest weight share %s, weight cv %s\n",
                e.ce_fits, static_cast<long long>(e.fit_steps), Fmt(e.ess).c_str(), Fmt(e.max_weight_share).c_str(),
                Fmt(e.weight_cv).c_str());
  if (e.method == "ams") std::printf("  splitting: %lld runs, %s levels a run on average\n", static_cast<long long>(e.episodes), Fmt(e.levels).c_str());
  std::fflush(stdout);
  for (const auto& w : e.warnings) std::fprintf(stderr, "mldm-ast: warning: %s\n", w.c_str());
}

double Walk1dExactOf(const search::SystemSpec& spec) {
  const auto& c = spec.configuration;
  return search::Walk1dExactFailureProbability(c.at("start").get<double>(), c.at("threshold").get<double>(),
                                               c.at("horizon").get<int>(), c.at("sigma").get<double>());
}

}  // namespace

int EstimateCommand(const EstimateArgs& a) {
  std::string label;
  const search::SystemSpec spec = SystemSpecOf(a, &label);
  search::EstimateConfig config = MakeConfig(a.method, a.budget, a.seed, a.reset_seed, a.threads, a.particles, a.population);
  if (a.exact && spec.kind != "walk1d") throw sim::InputError("--exact", "", "", "only for --system walk1d");
  if (a.repeat < 0 || a.repeat > 100000) throw sim::InputError("--repeat", "", std::to_string(a.repeat), "must be in [0, 1e5]");
  const auto factory = FactoryOf(spec);
  const auto t0 = std::chrono::steady_clock::now();
  if (a.repeat == 0) {
    const search::Estimate e = search::EstimateFailureProbability(factory, config);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json j = search::ToJson(e);
    j["system"] = label;
    j["seed"] = a.seed;
    j["reset_seed"] = a.reset_seed;
    j["budget"] = a.budget;
    j["wall_seconds"] = wall;
    if (a.exact) j["exact"] = Walk1dExactOf(spec);
    if (a.json) {
      std::cout << j.dump() << '\n';
      for (const auto& w : e.warnings) std::fprintf(stderr, "mldm-ast: warning: %s\n", w.c_str());
    } else {
      PrintEstimate(label, e, wall);
      if (a.exact) std::printf("  exact: %s\n", Fmt(j["exact"].get<double>()).c_str());
    }
    return 0;
  }
  // A study: `repeat` independent estimates; their spread against the reference.
  const double reference = a.exact ? Walk1dExactOf(spec) : NAN;
  std::vector<double> ps, steps, rel;
  int covered = 0, zero = 0;
  for (int r = 0; r < a.repeat; ++r) {
    config.seed = a.seed + static_cast<std::uint64_t>(r);
    const search::Estimate e = search::EstimateFailureProbability(factory, config);
    ps.push_back(e.p);
    steps.push_back(static_cast<double>(e.sim_steps));
    rel.push_back(e.rel_error);
    zero += e.p == 0.0;
    if (a.exact) covered += e.ci_low <= reference && reference <= e.ci_high;
    if (!a.json && isatty(fileno(stderr)))
      std::fprintf(stderr, "\r%s, %s: %d of %d estimates", label.c_str(), a.method.c_str(), r + 1, a.repeat);
  }
  if (!a.json && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  const double n = static_cast<double>(a.repeat);
  double mean = 0.0, mean_steps = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    mean += ps[i] / n;
    mean_steps += steps[i] / n;
  }
  const double ref = a.exact ? reference : mean;
  double mse = 0.0;
  for (double p : ps) mse += (p - ref) * (p - ref) / n;
  double mean_rel = 0.0;
  for (double r : rel) mean_rel += (std::isfinite(r) ? r : 0.0) / n;
  nlohmann::json j = {{"system", label},
                      {"method", a.method},
                      {"budget", a.budget},
                      {"repeat", a.repeat},
                      {"mean_p", mean},
                      {"relative_rmse", ref > 0.0 ? std::sqrt(mse) / ref : INFINITY},
                      {"mean_reported_rel_error", mean_rel},
                      {"mean_sim_steps", mean_steps},
                      {"zero_estimates", zero},
                      {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  if (a.exact) {
    j["exact"] = reference;
    j["coverage"] = covered / n;
  }
  if (!std::isfinite(j["relative_rmse"].get<double>())) j["relative_rmse"] = nullptr;
  if (a.json) {
    std::cout << j.dump() << '\n';
  } else {
    std::printf("%s, %s, %lld steps each, %d estimates: mean p %s, relative RMSE %s (against the %s), mean reported relative error %s, %s simulator steps on average\n",
                label.c_str(), a.method.c_str(), static_cast<long long>(a.budget), a.repeat, Fmt(mean).c_str(),
                j["relative_rmse"].is_null() ? "inf" : Fmt(j["relative_rmse"].get<double>()).c_str(), a.exact ? "exact value" : "mean",
                Fmt(mean_rel).c_str(), Fmt(mean_steps).c_str());
    if (a.exact)
      std::printf("  exact %s; the 95%% interval covered it in %d of %d estimates\n", Fmt(reference).c_str(), covered, a.repeat);
  }
  return 0;
}

int CompareCommand(const CompareConfigsArgs& a) {
  if (a.configs.empty()) throw sim::InputError("compare", "CONFIG", "", "give at least one configuration");
  if (a.out.empty()) throw sim::InputError("--out", "", "", "give the chart's path (.png or .svg)");
  const search::EstimateConfig config = MakeConfig(a.method, a.budget, a.seed, a.reset_seed, a.threads, a.particles, a.population);
  struct Row {
    std::string label;
    search::Estimate e;
  };
  std::vector<Row> rows;
  std::vector<search::SystemSpec> specs;
  // Every configuration is read and checked before any estimate runs.
  for (const std::string& c : a.configs) {
    SystemArgs s;
    s.system = a.system;
    s.scenario = a.scenario;
    s.planner = a.planner;
    s.sets = a.sets;
    std::string label = c;
    if (std::filesystem::exists(c)) {
      s.config = c;
      label = std::filesystem::path(c).stem().string();
    } else {
      std::stringstream ss(c);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) s.sets.push_back(item);
      if (c.find('=') == std::string::npos)
        throw sim::InputError(c, "", c, "neither a configuration file nor key=value[,key=value...]");
    }
    specs.push_back(SystemSpecOf(s));
    rows.push_back({label, {}});
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    rows[i].e = search::EstimateFailureProbability(FactoryOf(specs[i]), config);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!a.json) PrintEstimate(rows[i].label, rows[i].e, wall);
  }
  std::ostringstream md;
  md << "| configuration | p | 95% interval | relative error | failures | simulator steps |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    md << "| " << r.label << " | " << Fmt(r.e.p) << " | [" << Fmt(r.e.ci_low) << ", " << Fmt(r.e.ci_high) << "] | "
       << Fmt(r.e.rel_error) << " | " << r.e.failures << " | " << r.e.sim_steps << " |\n";
  sim::BarChart chart;
  chart.title = "P(failure), " + a.method + ", " + std::to_string(a.budget) + " simulator steps each, 95% intervals";
  chart.y_label = "probability of failure";
  for (const auto& r : rows) chart.bars.push_back({r.label, r.e.p, r.e.ci_low, r.e.ci_high});
  sim::WriteChart(chart, a.out);
  if (!a.table.empty()) sim::WriteFileAtomic(a.table, [&](std::ostream& os) { os << md.str(); });
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows) {
      nlohmann::json e = search::ToJson(r.e);
      e["configuration"] = r.label;
      j.push_back(e);
    }
    std::cout << nlohmann::json{{"estimates", j}, {"chart", a.out}}.dump() << '\n';
  } else {
    std::cout << md.str() << "chart: " << a.out << '\n';
  }
  return 0;
}

}  // namespace mldm
