#include "app/evaluate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "planner/stillness.h"
#include "search/configuration.h"
#include "sim/chart.h"
#include "sim/episode.h"
#include "sim/input.h"
#include "sim/stats.h"
#include "sim/world.h"

namespace mldm {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int) { g_interrupted.store(true); }

// A freeze: standing still, with frontiers left, longer than this (docs/PLANNER.md, "Robustness").
constexpr double kFreezeS = 60.0;

struct EpisodeResult {
  bool done = false;
  double covered_m2 = 0.0, rate = 0.0, distance_m = 0.0, wall_s = 0.0;
  int local_to_global = 0, global_to_local = 0, undone = 0, collisions = 0, hazards = 0;
  double longest_still_s = 0.0;
  std::vector<double> curve;  // covered m2 at 0, sample_s, 2 sample_s, ...
  double SwitchesPerMinute(double minutes) const { return (local_to_global + global_to_local) / minutes; }
  int Switches() const { return local_to_global + global_to_local; }
};

EpisodeResult RunOne(const sim::World& world, const planner::PlannerConfig& config, std::uint64_t seed, double minutes,
                     double sample_s) {
  EpisodeResult out;
  const auto t0 = std::chrono::steady_clock::now();
  planner::Planner stack(config, world, seed);
  planner::StillnessMonitor still(stack);
  planner::EpisodeCursor episode{sim::Reset(world, seed)};
  const sim::EpisodeState& s = episode.state;
  const auto ticks = static_cast<std::int64_t>(std::llround(minutes * 60.0 * world.params().tick_hz));
  const auto every = std::max<std::int64_t>(1, std::llround(sample_s * world.params().tick_hz));
  out.curve.push_back(s.coverage.CoveredM2());
  // The episode loop a curve sample at a time; a lost robot covers nothing more, so its curve
  // stays flat to the end.
  for (std::int64_t t = 0; t < ticks;) {
    if (g_interrupted.load(std::memory_order_relaxed)) return out;  // not done: left out of the table
    const std::int64_t next = std::min(ticks, (t / every + 1) * every);
    if (s.alive) planner::RunTicks(world, stack, episode, next, false, &still);
    t = next;
    if (t % every == 0) out.curve.push_back(s.coverage.CoveredM2());
  }
  out.done = true;
  out.covered_m2 = s.coverage.CoveredM2();
  out.rate = out.covered_m2 / minutes;
  out.distance_m = s.distance_m;
  out.local_to_global = stack.switches_local_to_global();
  out.global_to_local = stack.switches_global_to_local();
  out.undone = stack.switches_undone();
  out.longest_still_s = still.longest_s();
  for (const auto& e : s.events) (e.kind == sim::EventKind::kCollision ? out.collisions : out.hazards) += 1;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::string Cell(const sim::Interval& i, int decimals) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f [%.*f, %.*f]", decimals, i.mean, decimals, i.lo, decimals, i.hi);
  return buf;
}

std::string Number(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

nlohmann::json IntervalJson(const sim::Interval& i) { return {{"mean", i.mean}, {"lo", i.lo}, {"hi", i.hi}}; }

// A mean interval of a quantity that cannot be negative.
sim::Interval NonNegative(const std::vector<double>& values) {
  sim::Interval i = sim::MeanInterval(values);
  i.lo = std::max(i.lo, 0.0);
  return i;
}

double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double m = 0.0, s = 0.0;
  for (double x : v) m += x / static_cast<double>(v.size());
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

bool IsFamily(const std::string& name) { return name == "subway" || name == "maze" || name == "cave"; }

}  // namespace

int Evaluate(const EvaluateArgs& a) {
  if (a.out.empty()) throw sim::InputError("--out", "", "", "give an output directory");
  if (!(a.minutes > 0.0) || a.minutes > 24 * 60) throw sim::InputError("--minutes", "", std::to_string(a.minutes), "must be in (0, 1440]");
  if (!(a.sample_s > 0.0)) throw sim::InputError("--sample", "", std::to_string(a.sample_s), "must be positive");
  if (a.seeds.empty()) throw sim::InputError("--seeds", "", "", "give at least one seed");
  if (a.layouts < 1 || a.layouts > 1000) throw sim::InputError("--layouts", "", std::to_string(a.layouts), "must be in [1, 1000]");
  for (const auto& p : a.planners)
    if (!planner::FindPlannerKind(p)) throw sim::InputError("--planners", "", p, "expected " + planner::PlannerKindList());
  if (a.layouts > 1)
    for (const auto& name : a.scenarios)
      if (!IsFamily(name))
        throw sim::InputError("--scenarios", "", name, "--layouts takes the generated families by name: subway, maze, cave");
  Configuration config;
  config.Load(a.config, a.sets);
  // The worlds: each scenario as given, or layouts 1..N of a family (its generator seeds;
  // layout 1 is the family's default world).
  const std::size_t layouts = static_cast<std::size_t>(a.layouts);
  std::vector<std::vector<std::unique_ptr<const sim::World>>> worlds(a.scenarios.size());
  for (std::size_t si = 0; si < a.scenarios.size(); ++si)
    for (std::size_t li = 0; li < layouts; ++li) {
      const std::string name = layouts > 1 ? a.scenarios[si] + ":" + std::to_string(li + 1) : a.scenarios[si];
      worlds[si].push_back(std::make_unique<const sim::World>(sim::LoadScenario(name), config.sim));
    }
  // Each scenario's label in the table and file names: its name (a path's scenario is named in
  // the file), made file-safe and unique.
  std::vector<std::string> label;
  for (std::size_t i = 0; i < a.scenarios.size(); ++i) {
    std::string l = worlds[i].front()->scenario().name;
    if (const auto colon = a.scenarios[i].find(':'); colon != std::string::npos && a.scenarios[i].find('/') == std::string::npos)
      l += "-" + a.scenarios[i].substr(colon + 1);
    l = sim::FileSafe(std::move(l));
    if (l.empty()) l = "scenario";
    while (std::find(label.begin(), label.end(), l) != label.end()) l += "_" + std::to_string(i);
    label.push_back(l);
  }
  sim::PrepareOutputDirectory(a.out, "--out");

  struct Job {
    std::size_t scenario, layout, planner;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  for (std::size_t si = 0; si < a.scenarios.size(); ++si)
    for (std::size_t li = 0; li < layouts; ++li)
      for (std::size_t pi = 0; pi < a.planners.size(); ++pi)
        for (std::uint64_t seed : a.seeds) jobs.push_back({si, li, pi, seed});
  std::vector<EpisodeResult> results(jobs.size());

  g_interrupted = false;
  auto previous_int = std::signal(SIGINT, OnInterrupt);
  auto previous_term = std::signal(SIGTERM, OnInterrupt);
  std::mutex print;
  std::atomic<int> finished{0};
  const auto start = std::chrono::steady_clock::now();
  {
    const int threads = a.threads > 0 ? a.threads : static_cast<int>(tbb::info::default_concurrency());
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    // One episode per task; each is a pure function of its inputs, so the thread count changes
    // only the order in which they finish.
    tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
      const Job& j = jobs[i];
      planner::PlannerConfig pc = config.planner;
      pc.kind = a.planners[j.planner];
      results[i] = RunOne(*worlds[j.scenario][j.layout], pc, j.seed, a.minutes, a.sample_s);
      if (!results[i].done) return;
      const int n = ++finished;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::string layout = layouts > 1 ? " layout " + std::to_string(j.layout + 1) : "";
      std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "[%d/%zu, %.0f s, about %.0f s left] %s%s %s seed %llu: %.0f m2\n", n, jobs.size(), elapsed,
                   elapsed / n * static_cast<double>(jobs.size() - static_cast<std::size_t>(n)),
                   label[j.scenario].c_str(), layout.c_str(), a.planners[j.planner].c_str(),
                   static_cast<unsigned long long>(j.seed), results[i].covered_m2);
    });
  }
  std::signal(SIGINT, previous_int);
  std::signal(SIGTERM, previous_term);
  const bool interrupted = g_interrupted.load();

  // The episodes, the table and the charts, from whatever finished.
  nlohmann::json doc = {{"format", "mldm-ast/evaluation@1"}, {"minutes", a.minutes}, {"sample_s", a.sample_s},
                        {"layouts", a.layouts}, {"complete", !interrupted}, {"episodes", nlohmann::json::array()},
                        {"summary", nlohmann::json::array()}, {"per_layout", nlohmann::json::array()}};
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const EpisodeResult& r = results[i];
    if (!r.done) continue;
    doc["episodes"].push_back({{"scenario", label[jobs[i].scenario]}, {"layout", jobs[i].layout + 1},
                               {"planner", a.planners[jobs[i].planner]}, {"seed", jobs[i].seed},
                               {"covered_m2", r.covered_m2}, {"rate_m2_per_min", r.rate}, {"distance_m", r.distance_m},
                               {"collisions", r.collisions}, {"hazards", r.hazards},
                               {"switches", {{"local_to_global", r.local_to_global}, {"global_to_local", r.global_to_local}, {"undone_within_5s", r.undone}}},
                               {"longest_still_s", r.longest_still_s}, {"wall_seconds", r.wall_s},
                               {"coverage_curve_m2", r.curve}});
  }
  const std::string minutes_text = std::to_string(static_cast<int>(a.minutes));
  const std::string over = layouts > 1 ? "layout means" : "episodes";
  std::string table = "| scenario | planner | episodes | rate (m2/min) | " + minutes_text +
                      "-min coverage (m2) | switches per min | undone in 5 s | frozen | collisions per episode |\n"
                      "|---|---|---|---|---|---|---|---|---|\n";
  std::string spread = "| scenario | planner | layouts | coverage of the layouts: lowest, highest (m2) | sd across layouts (m2) | "
                       "sd within a layout (m2) |\n|---|---|---|---|---|---|\n";
  std::vector<std::string> charts;
  std::vector<sim::LineChart> pending;
  for (std::size_t si = 0; si < a.scenarios.size(); ++si) {
    sim::LineChart chart;
    chart.title = label[si] + ": covered area, mean and 95% interval over " +
                  (layouts > 1 ? std::to_string(layouts) + " layouts (" + std::to_string(a.seeds.size()) + " seeds each)"
                               : std::to_string(a.seeds.size()) + " seeds");
    chart.x_label = "time (min)";
    chart.y_label = "covered area (m2)";
    for (std::size_t pi = 0; pi < a.planners.size(); ++pi) {
      // By layout: each layout's finished episodes.
      std::vector<std::vector<const EpisodeResult*>> by_layout(layouts);
      std::vector<const EpisodeResult*> done;
      for (std::size_t i = 0; i < jobs.size(); ++i)
        if (jobs[i].scenario == si && jobs[i].planner == pi && results[i].done) {
          by_layout[jobs[i].layout].push_back(&results[i]);
          done.push_back(&results[i]);
        }
      if (done.empty()) continue;
      // The units the intervals are over: episodes, or (with layouts) the layouts' means.
      std::vector<std::vector<const EpisodeResult*>> units;
      if (layouts > 1) {
        for (const auto& l : by_layout)
          if (!l.empty()) units.push_back(l);
      } else {
        for (const auto* r : done) units.push_back({r});
      }
      auto mean_of = [](const std::vector<const EpisodeResult*>& rs, auto field) {
        double s = 0.0;
        for (const auto* r : rs) s += field(*r);
        return s / static_cast<double>(rs.size());
      };
      std::vector<double> rates, covers, collisions, switches;
      int frozen = 0;
      for (const auto& u : units) {
        rates.push_back(mean_of(u, [](const EpisodeResult& r) { return r.rate; }));
        covers.push_back(mean_of(u, [](const EpisodeResult& r) { return r.covered_m2; }));
        collisions.push_back(mean_of(u, [](const EpisodeResult& r) { return static_cast<double>(r.collisions); }));
        switches.push_back(mean_of(u, [&](const EpisodeResult& r) { return r.SwitchesPerMinute(a.minutes); }));
      }
      int all_switches = 0, undone = 0;
      for (const auto* r : done) {
        frozen += r->longest_still_s > kFreezeS ? 1 : 0;
        all_switches += r->Switches();
        undone += r->undone;
      }
      // The share of switches that the next switch undid within 5 s, over all episodes.
      const double undone_share = all_switches > 0 ? static_cast<double>(undone) / all_switches : 0.0;
      const sim::Interval ri = NonNegative(rates), ci = NonNegative(covers), ki = NonNegative(collisions),
                          wi = NonNegative(switches);
      table += "| " + label[si] + " | " + a.planners[pi] + " | " + std::to_string(done.size()) + " | " + Cell(ri, 1) +
               " | " + Cell(ci, 0) + " | " + Cell(wi, 2) + " | " + (all_switches > 0 ? Number(100.0 * undone_share, 0) + "%" : "-") +
               " | " + std::to_string(frozen) + " | " + Cell(ki, 1) + " |\n";
      nlohmann::json summary = {{"scenario", label[si]}, {"planner", a.planners[pi]}, {"episodes", done.size()},
                                {"interval_over", over}, {"rate_m2_per_min", IntervalJson(ri)},
                                {"covered_m2", IntervalJson(ci)}, {"switches_per_min", IntervalJson(wi)}, {"switches_undone_share", undone_share},
                                {"collisions_per_episode", IntervalJson(ki)}, {"frozen_episodes", frozen}};
      if (layouts > 1) {
        // How much the layout matters against how much the noise does.
        std::vector<double> within;
        for (std::size_t li = 0; li < layouts; ++li) {
          std::vector<double> c;
          for (const auto* r : by_layout[li]) c.push_back(r->covered_m2);
          if (c.size() > 1) within.push_back(StdDev(c));
          if (!c.empty())
            doc["per_layout"].push_back({{"scenario", label[si]}, {"layout", li + 1}, {"planner", a.planners[pi]},
                                         {"episodes", c.size()}, {"covered_m2", IntervalJson(NonNegative(c))}});
        }
        const double across = StdDev(covers);
        double within_mean = 0.0;
        for (double w : within) within_mean += w / static_cast<double>(within.size());
        const auto [lo, hi] = std::minmax_element(covers.begin(), covers.end());
        spread += "| " + label[si] + " | " + a.planners[pi] + " | " + std::to_string(units.size()) + " | " +
                  Number(*lo, 0) + ", " + Number(*hi, 0) + " | " + Number(across, 0) + " | " +
                  (within.empty() ? "" : Number(within_mean, 0)) + " |\n";
        summary["covered_m2_across_layouts"] = {{"sd", across}, {"lowest", *lo}, {"highest", *hi}};
        if (!within.empty()) summary["covered_m2_within_layout_sd"] = within_mean;
      }
      doc["summary"].push_back(summary);
      // The coverage curve: the mean over the units at every sample, with its interval.
      sim::ChartSeries series;
      series.name = a.planners[pi];
      const std::size_t points = done.front()->curve.size();
      for (std::size_t k = 0; k < points; ++k) {
        std::vector<double> at;
        for (const auto& u : units) {
          double s = 0.0;
          for (const auto* r : u) s += r->curve[k];
          at.push_back(s / static_cast<double>(u.size()));
        }
        const sim::Interval iv = NonNegative(at);
        series.x.push_back(static_cast<double>(k) * a.sample_s / 60.0);
        series.y.push_back(iv.mean);
        series.lo.push_back(iv.lo);
        series.hi.push_back(iv.hi);
      }
      chart.series.push_back(std::move(series));
    }
    if (chart.series.empty()) continue;
    charts.push_back((std::filesystem::path(a.out) / ("coverage-" + label[si] + ".png")).string());
    pending.push_back(std::move(chart));
  }
  if (layouts > 1) {
    table += "\nIntervals over the " + std::to_string(layouts) + " layouts' means (each over " + std::to_string(a.seeds.size()) +
             " seeds); frozen: episodes standing still over " + Number(kFreezeS, 0) + " s with frontiers left.\n\n" + spread;
  } else {
    table += "\nfrozen: episodes standing still over " + Number(kFreezeS, 0) + " s with frontiers left.\n";
  }
  const std::string table_path = (std::filesystem::path(a.out) / "table.md").string();
  const std::string json_path = (std::filesystem::path(a.out) / "evaluation.json").string();
  sim::WriteFileAtomic(table_path, [&](std::ostream& os) { os << table; });
  sim::WriteFileAtomic(json_path, [&](std::ostream& os) { os << doc.dump(1) << '\n'; });
  for (std::size_t c = 0; c < pending.size(); ++c) sim::WriteChart(pending[c], charts[c]);
  if (a.json) {
    std::cout << nlohmann::json{{"table", table_path}, {"episodes", json_path}, {"charts", charts},
                                {"complete", !interrupted}, {"summary", doc["summary"]}}
                     .dump()
              << '\n';
  } else {
    std::cout << table << "wrote " << table_path << ", " << json_path;
    for (const auto& c : charts) std::cout << ", " << c;
    std::cout << '\n';
  }
  if (interrupted) {
    std::cerr << "mldm-ast: interrupted; the files hold the " << finished.load() << " episodes that finished\n";
    return 130;
  }
  return 0;
}

}  // namespace mldm
