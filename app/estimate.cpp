#include "app/estimate.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/common.h"
#include "app/mpi.h"
#include "ast/trace.h"
#include "search/case.h"
#include "ast/estimate.h"
#include "search/estimate_checkpoint.h"
#include "sim/chart.h"
#include "sim/input.h"
#include "sim/stats.h"

namespace mldm {

namespace {

ast::EstimateConfig MakeConfig(const std::string& method, std::int64_t budget, std::uint64_t seed,
                                  std::optional<std::uint64_t> reset_seed, int threads, int particles, int runs, int population) {
  if (budget < 1 || budget > 100000000000LL) throw sim::InputError("--steps", "", std::to_string(budget), "must be in [1, 1e11] simulator steps");
  if (threads < 0 || threads > 4096) throw sim::InputError("--threads", "", std::to_string(threads), "must be in [0, 4096]");
  if (particles < 2 || particles > 1000000) throw sim::InputError("--particles", "", std::to_string(particles), "must be in [2, 1e6]");
  if (runs < 0 || runs > 1000000) throw sim::InputError("--runs", "", std::to_string(runs), "must be in [0, 1e6]");
  if (runs > 0 && method != "ams") throw sim::InputError("--runs", "", std::to_string(runs), "only for --method ams");
  if (population < 2 || population > 10000000) throw sim::InputError("--population", "", std::to_string(population), "must be in [2, 1e7]");
  ast::EstimateConfig c;
  c.method = method;
  c.budget.sim_steps = budget;
  c.seed = seed;
  c.reset_seed = reset_seed;
  c.threads = threads;
  c.ams_particles = particles;
  c.ams_runs = runs;
  c.ce_population = population;
  c.Validate();
  return c;
}

// The scenarios an estimate is over: --scenario alone, or `layouts` generator seeds of its
// family (FAMILY: 1..N; FAMILY:S: S..S+N-1), or the range FAMILY:A-B. Layout 1 is the
// family's default world.
std::vector<std::string> LayoutScenarios(const std::string& scenario, int layouts) {
  if (layouts < 1 || layouts > 1000) throw sim::InputError("--layouts", "", std::to_string(layouts), "must be in [1, 1000]");
  const auto colon = scenario.find(':');
  const std::string family = scenario.substr(0, colon);
  const bool generated = family == "subway" || family == "maze" || family == "cave";
  const std::string seeds = colon == std::string::npos ? "" : scenario.substr(colon + 1);
  // A layout's seed as every file writes seeds (ast::ParseSeedText), up to 1e9 so that a range
  // stays small enough to list.
  auto number = [&](const std::string& t) {
    const std::uint64_t v = ast::ParseSeedText(t, "--scenario " + scenario, "layout");
    if (v > 1000000000ull) throw sim::InputError("--scenario " + scenario, "layout", t, "layout seeds go up to 1e9");
    return v;
  };
  std::uint64_t first = 1, last = 1;
  if (const auto dash = seeds.find('-'); generated && dash != std::string::npos) {
    first = number(seeds.substr(0, dash));
    last = number(seeds.substr(dash + 1));
    if (last < first || last - first >= 1000)
      throw sim::InputError("--scenario " + scenario, "", seeds, "a layout range FIRST-LAST needs FIRST <= LAST, at most 1000 layouts");
    if (layouts > 1) throw sim::InputError("--layouts", "", std::to_string(layouts), "not with a layout range in --scenario");
  } else if (layouts > 1) {
    if (!generated)
      throw sim::InputError("--layouts", "", std::to_string(layouts), "takes a generated family as --scenario: subway, maze or cave");
    first = seeds.empty() ? 1 : number(seeds);
    last = first + static_cast<std::uint64_t>(layouts) - 1;
  } else {
    return {scenario};
  }
  std::vector<std::string> out;
  for (std::uint64_t l = first; l <= last; ++l) out.push_back(family + ":" + std::to_string(l));
  return out;
}

// The systems of the estimate (one per layout) and its label, "cave, mldm" or
// "cave layouts 1-10, mldm".
std::vector<search::SystemSpec> SystemsOf(const SystemArgs& a, int layouts, std::string* label,
                                          std::vector<std::string>* names = nullptr) {
  std::vector<search::SystemSpec> specs;
  // No scenario (walk1d) is one system; with --layouts, LayoutScenarios says it needs a family.
  const std::vector<std::string> scenarios =
      a.scenario.empty() && layouts == 1 ? std::vector<std::string>{""} : LayoutScenarios(a.scenario, layouts);
  if (names) *names = a.scenario.empty() ? std::vector<std::string>{} : scenarios;
  for (const std::string& scenario : scenarios) {
    SystemArgs one = a;
    one.scenario = scenario;
    specs.push_back(SystemSpecOf(one, specs.empty() ? label : nullptr));
  }
  if (label && scenarios.size() > 1) {
    const std::string planner = label->substr(label->rfind(", ") + 2);
    const auto colon = scenarios.front().find(':');
    *label = scenarios.front().substr(0, colon) + " layouts " + scenarios.front().substr(colon + 1) + "-" +
             scenarios.back().substr(colon + 1) + ", " + planner;
  }
  return specs;
}

// Each spec is read and checked once, with its errors, and its world built once: every worker
// thread's system of that spec shares it.
ast::SimulationFactories FactoriesOf(const std::vector<search::SystemSpec>& specs) {
  ast::SimulationFactories out;
  for (const auto& spec : specs) {
    auto factory = std::make_shared<const search::SystemFactory>(spec, "estimate");
    out.push_back([factory]() -> std::unique_ptr<ast::Simulation> { return factory->Make(); });
  }
  return out;
}

std::string Fmt(double v) {
  char b[32];
  if (!std::isfinite(v)) return "inf";
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

void PrintEstimate(const std::string& label, const ast::Estimate& e, double seconds, const std::vector<std::string>& layouts) {
  std::printf("%s, %s: p = %s, %s%% interval [%s, %s], relative error %s, %lld simulator steps (%.2f s)\n", label.c_str(),
              e.method.c_str(), Fmt(e.p).c_str(), "95", Fmt(e.ci_low).c_str(), Fmt(e.ci_high).c_str(), Fmt(e.rel_error).c_str(),
              static_cast<long long>(e.sim_steps), seconds);
  std::printf("  p is %s\n", e.probability_of.c_str());
  for (const auto& [kind, k] : e.by_kind)
    std::printf("  %-12s p = %s [%s, %s], %lld failing\n", kind.c_str(), Fmt(k.p).c_str(), Fmt(k.ci_low).c_str(), Fmt(k.ci_high).c_str(),
                static_cast<long long>(k.failures));
  if (e.method == "is")
    std::printf("  importance sampling: %d cross-entropy fits (%lld steps), effective sample size %s, largest weight share %s, weight cv %s\n",
                e.ce_fits, static_cast<long long>(e.fit_steps), Fmt(e.ess).c_str(), Fmt(e.max_weight_share).c_str(),
                Fmt(e.weight_cv).c_str());
  if (e.method == "ams") {
    std::printf("  splitting: %lld runs of %lld episodes in all (bootstrap-t interval over the runs)", static_cast<long long>(e.runs),
                static_cast<long long>(e.episodes));
    if (e.pilot_runs > 0) std::printf(" after a pilot of %lld (%lld steps, not in the estimate)", static_cast<long long>(e.pilot_runs),
                                      static_cast<long long>(e.pilot_steps));
    std::printf(", %s levels a run on average, a run's relative sd %s (ideal %s)\n", Fmt(e.levels).c_str(), Fmt(e.run_rel_sd).c_str(),
                Fmt(e.ideal_run_rel_sd).c_str());
  }
  if (e.p_by_system.size() > 1) {
    std::printf("  by layout:");
    for (std::size_t l = 0; l < e.p_by_system.size(); ++l)
      std::printf("%s %s %s (%lld started)", l ? "," : "", l < layouts.size() ? layouts[l].c_str() : "?", Fmt(e.p_by_system[l]).c_str(),
                  static_cast<long long>(e.starts_by_system[l]));
    std::printf("\n");
  }
  std::fflush(stdout);
  for (const auto& w : e.warnings) std::fprintf(stderr, "mldm-ast: warning: %s\n", w.c_str());
}

// One estimate's progress line on stderr (rank 0's, under MPI), from a thread of its own so that
// it moves while a long batch (a splitting run of the robot takes minutes) is running.
class Ticker {
 public:
  Ticker(std::string label, std::int64_t budget, int processes, bool show)
      : label_(std::move(label)), budget_(budget), processes_(processes), show_(show), t0_(std::chrono::steady_clock::now()) {
    if (show_) thread_ = std::thread([this] { Loop(); });
  }
  ~Ticker() { Stop(); }
  Ticker(const Ticker&) = delete;
  Ticker& operator=(const Ticker&) = delete;

  ast::EstimateHooks Hooks(const ast::Processes* processes) {
    ast::EstimateHooks h;
    h.processes = processes;
    h.cancel = &g_interrupted;
    h.live_steps = &live_;
    h.progress = [this](const ast::EstimateProgress& p) {
      std::lock_guard<std::mutex> lock(mu_);
      last_ = p;
    };
    return h;
  }
  // Ends the line (and the thread).
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (done_) return;
      done_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::string Text() {
    std::lock_guard<std::mutex> lock(mu_);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    // Batches are counted when done, by every process; the live count is this process's.
    const std::int64_t steps = std::max(last_.sim_steps, live_.load() * processes_);
    char text[512];
    // A budget of 0: the work is a number of splitting runs, not of steps.
    if (budget_ > 0)
      std::snprintf(text, sizeof text, "%s: %s%lld of %lld simulator steps (%.0f%%), %.0f s elapsed", label_.c_str(),
                    processes_ > 1 ? "about " : "", static_cast<long long>(steps), static_cast<long long>(budget_),
                    100.0 * std::min(1.0, static_cast<double>(steps) / static_cast<double>(budget_)), elapsed);
    else
      std::snprintf(text, sizeof text, "%s: %s%lld simulator steps, %.0f s elapsed", label_.c_str(), processes_ > 1 ? "about " : "",
                    static_cast<long long>(steps), elapsed);
    std::string line = text;
    if (steps > 0 && budget_ > steps) {
      std::snprintf(text, sizeof text, ", about %.0f s left", elapsed * static_cast<double>(budget_ - steps) / static_cast<double>(steps));
      line += text;
    }
    if (last_.stage == "runs" || last_.stage == "pilot") {
      std::snprintf(text, sizeof text, "; %s%lld of %lld splitting runs done, %lld failing particles", last_.stage == "pilot" ? "pilot: " : "",
                    static_cast<long long>(last_.runs), static_cast<long long>(last_.planned), static_cast<long long>(last_.failures));
      line += text;
    } else if (!last_.stage.empty()) {
      std::snprintf(text, sizeof text, "; %s%lld episodes, %lld failing", last_.stage == "fit" ? "cross-entropy fit: " : "",
                    static_cast<long long>(last_.episodes), static_cast<long long>(last_.failures));
      line += text;
    }
    return line;
  }
  void Loop() {
    StatusLine status;
    std::unique_lock<std::mutex> lock(mu_);
    while (!done_) {
      cv_.wait_for(lock, std::chrono::milliseconds(200));
      if (done_) break;
      if (!status.Due()) continue;
      lock.unlock();
      status.Print(Text(), false);
      lock.lock();
    }
    lock.unlock();
    if (status.tty()) status.Print(Text(), true);
  }

  std::string label_;
  std::int64_t budget_;
  int processes_;
  bool show_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<std::int64_t> live_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  ast::EstimateProgress last_;
  bool done_ = false;
  std::thread thread_;
};

// MPI for an estimate: every rank runs a share of each batch (ast::Processes).
struct Spread {
  explicit Spread(const MpiPlace& place) : session(place) {
    processes.rank = session.rank();
    processes.size = session.size();
    processes.all_gather = [this](const std::string& s) { return session.AllGather(s); };
  }
  MpiSession session;
  ast::Processes processes;
  bool root() const { return processes.rank == 0; }
};

// Runs `check` (reading and checking the input) before any communication, the same on every
// rank: bad input is rank 0's to report (the InputError goes on); false on the other ranks,
// which then end with status 2.
template <typename Check>
bool InputChecked(const MpiPlace& place, Check check) {
  try {
    if (place.size > 1 && !MpiAvailable())
      throw sim::InputError("mpirun", "", std::to_string(place.size) + " processes", "this build has no MPI");
    check();
  } catch (const sim::InputError&) {
    if (place.rank != 0) return false;
    throw;
  }
  return true;
}

double Walk1dExactOf(const search::SystemSpec& spec) {
  const auto& c = spec.configuration;
  return ast::Walk1dExactFailureProbability(c.at("start").get<double>(), c.at("threshold").get<double>(),
                                               c.at("horizon").get<int>(), c.at("sigma").get<double>());
}

}  // namespace

int EstimateCommand(const EstimateArgs& a) {
  const MpiPlace place = MpiPlaceFromEnvironment();
  std::string label;
  std::vector<search::SystemSpec> specs;
  std::vector<std::string> layouts;
  ast::EstimateConfig config;
  ast::SimulationFactories factory;
  // With --checkpoint or --resume: the checkpoint, its journal extended as the estimate runs.
  search::EstimateCheckpoint ck;
  const std::string ck_path = a.resume.empty() ? a.checkpoint : a.resume;
  bool exact = a.exact;
  const bool good = InputChecked(place, [&] {
    if (!std::isfinite(a.checkpoint_s) || a.checkpoint_s <= 0 || a.checkpoint_s > 1e6)
      throw sim::InputError("--checkpoint-every", "", std::to_string(a.checkpoint_s), "must be in (0, 1e6] seconds");
    if (!a.resume.empty()) {
      for (const std::string& o : a.given) throw sim::InputError(o, "", "", "not with --resume: the estimate comes from its checkpoint");
      if (!a.checkpoint.empty())
        throw sim::InputError("--checkpoint", "", a.checkpoint, "not with --resume: the checkpoint resumed is the one written");
      if (a.threads < 0 || a.threads > 4096) throw sim::InputError("--threads", "", std::to_string(a.threads), "must be in [0, 4096]");
      ck = search::ReadEstimateCheckpoint(a.resume);
      specs = ck.systems;
      label = ck.label;
      layouts = ck.layouts;
      config = ck.config;
      config.threads = a.threads;
      exact = ck.exact;
    } else {
      specs = SystemsOf(a, a.layouts, &label, &layouts);
      config = MakeConfig(a.method, a.budget, a.seed, a.reset_seed, a.threads, a.particles, a.runs, a.population);
      if (a.exact && specs.front().kind != "walk1d") throw sim::InputError("--exact", "", "", "only for --system walk1d");
      if (a.repeat < 0 || a.repeat > 100000) throw sim::InputError("--repeat", "", std::to_string(a.repeat), "must be in [0, 1e5]");
      if (!a.checkpoint.empty()) {
        if (a.repeat > 0) throw sim::InputError("--checkpoint", "", a.checkpoint, "not with --repeat");
        if (std::filesystem::exists(a.checkpoint))
          throw sim::InputError(a.checkpoint, "--checkpoint", "", "is there already: continue it with --resume, or remove it");
        const std::string dir = std::filesystem::path(a.checkpoint).parent_path().string();
        sim::PrepareOutputDirectory(dir.empty() ? "." : dir, "--checkpoint");
        ck.systems = specs;
        ck.label = label;
        ck.layouts = layouts;
        ck.config = config;
        ck.exact = a.exact;
      }
    }
    factory = FactoriesOf(specs);
  });
  if (!good) return 2;
  Spread spread(place);
  const bool root = spread.root();
  InterruptGuard guard;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string what = label + ", " + config.method + (place.size > 1 ? ", " + std::to_string(place.size) + " processes" : "");
  if (a.repeat == 0) {
    Ticker ticker(what, config.ams_runs > 0 ? 0 : config.budget.sim_steps, place.size, root);
    ast::EstimateHooks hooks = ticker.Hooks(&spread.processes);
    const double elapsed_before = ck.elapsed_s;
    auto since_start = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    // Rank 0 writes the checkpoint (every rank holds the same journal).
    auto save = [&](bool complete) {
      ck.complete = complete;
      ck.elapsed_s = elapsed_before + since_start();
      search::WriteEstimateCheckpoint(ck_path, ck);
    };
    auto last_save = std::chrono::steady_clock::now();
    if (!ck_path.empty()) {
      // A write killed mid-way left its temporary file: the checkpoint itself is whole.
      const std::filesystem::path p(ck_path);
      if (root) sim::RemoveStaleTemporaries(p.parent_path().empty() ? "." : p.parent_path().string(), p.filename().string());
      hooks.journal = &ck.journal;
      if (root) {
        save(ck.complete);  // at once: the file is there (and writable) from the start
        hooks.journaled = [&](const ast::EstimateJournal&) {
          if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_save).count() < a.checkpoint_s) return;
          save(false);
          last_save = std::chrono::steady_clock::now();
        };
      }
    }
    const ast::Estimate e = ast::EstimateFailureProbability(factory, config, hooks);
    ticker.Stop();
    const double wall = since_start();
    if (!root) return 0;
    if (!ck_path.empty()) save(!e.interrupted);
    nlohmann::json j = ast::ToJson(e);
    j["system"] = label;
    j["seed"] = config.seed;
    j["reset_seed"] = config.reset_seed ? nlohmann::json(*config.reset_seed) : nlohmann::json(nullptr);
    j["layouts"] = layouts;
    j["budget"] = {{"sim_steps", config.budget.sim_steps}};
    j["wall_seconds"] = wall;
    j["processes"] = place.size;
    if (!ck_path.empty()) j["checkpoint"] = ck_path;
    if (exact) j["exact"] = Walk1dExactOf(specs.front());
    if (a.json) {
      std::cout << j.dump() << '\n';
      for (const auto& w : e.warnings) std::fprintf(stderr, "mldm-ast: warning: %s\n", w.c_str());
    } else {
      PrintEstimate(label, e, wall, layouts);
      if (exact) std::printf("  exact: %s\n", Fmt(j["exact"].get<double>()).c_str());
    }
    if (e.interrupted && !ck_path.empty())
      std::fprintf(stderr, "mldm-ast: interrupted; the checkpoint holds what was done: --resume %s continues it\n", ck_path.c_str());
    return e.interrupted ? 130 : 0;
  }
  // A study: `repeat` independent estimates; their spread against the reference.
  const double reference = a.exact ? Walk1dExactOf(specs.front()) : NAN;
  std::vector<double> ps, steps, rel;
  int covered = 0, zero = 0;
  ast::EstimateHooks hooks;
  hooks.processes = &spread.processes;
  hooks.cancel = &g_interrupted;
  int done = 0;
  for (int r = 0; r < a.repeat; ++r) {
    config.seed = a.seed + static_cast<std::uint64_t>(r);
    const ast::Estimate e = ast::EstimateFailureProbability(factory, config, hooks);
    if (e.interrupted) break;  // the study is over the estimates finished
    ++done;
    ps.push_back(e.p);
    steps.push_back(static_cast<double>(e.sim_steps));
    rel.push_back(e.rel_error);
    zero += e.p == 0.0;
    if (a.exact) covered += e.ci_low <= reference && reference <= e.ci_high;
    if (root && !a.json && isatty(fileno(stderr)))
      std::fprintf(stderr, "\r%s: %d of %d estimates", what.c_str(), r + 1, a.repeat);
  }
  if (root && !a.json && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
  if (!root) return 0;
  const bool interrupted = done < a.repeat;
  if (done == 0) {
    std::fprintf(stderr, "mldm-ast: interrupted before the first estimate was done\n");
    return 130;
  }
  const double n = static_cast<double>(done);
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
                      {"budget", {{"sim_steps", a.budget}}},
                      {"repeat", done},
                      {"interrupted", interrupted},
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
                label.c_str(), a.method.c_str(), static_cast<long long>(a.budget), done, Fmt(mean).c_str(),
                j["relative_rmse"].is_null() ? "inf" : Fmt(j["relative_rmse"].get<double>()).c_str(), a.exact ? "exact value" : "mean",
                Fmt(mean_rel).c_str(), Fmt(mean_steps).c_str());
    if (a.exact)
      std::printf("  exact %s; the 95%% interval covered it in %d of %d estimates\n", Fmt(reference).c_str(), covered, done);
  }
  if (interrupted) {
    std::fprintf(stderr, "mldm-ast: interrupted after %d of %d estimates; the figures are over those\n", done, a.repeat);
    return 130;
  }
  return 0;
}

int CompareCommand(const CompareConfigsArgs& a) {
  const MpiPlace place = MpiPlaceFromEnvironment();
  struct Row {
    std::string label;
    ast::Estimate e;
  };
  std::vector<Row> rows;
  std::vector<ast::SimulationFactories> factories;
  std::vector<std::string> layouts;
  ast::EstimateConfig config;
  // Every configuration is read and checked before any estimate runs (and before any
  // communication: only rank 0 reports bad input).
  const bool good = InputChecked(place, [&] {
    if (a.configs.empty()) throw sim::InputError("compare", "CONFIG", "", "give at least one configuration");
    if (a.out.empty()) throw sim::InputError("--out", "", "", "give the chart's path (.png or .svg)");
    const std::string ext = std::filesystem::path(a.out).extension().string();
    if (ext != ".png" && ext != ".svg") throw sim::InputError(a.out, "--out", a.out, "the chart must end in .png or .svg");
    for (const std::string& f : {a.out, a.table}) {
      const std::filesystem::path dir = std::filesystem::path(f).parent_path();
      if (!f.empty() && !dir.empty() && !std::filesystem::is_directory(dir))
        throw sim::InputError(f, "", dir.string(), "no such directory");
    }
    config = MakeConfig(a.method, a.budget, a.seed, a.reset_seed, a.threads, a.particles, a.runs, a.population);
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
      factories.push_back(FactoriesOf(SystemsOf(s, a.layouts, nullptr, &layouts)));
      rows.push_back({label, {}});
    }
  });
  if (!good) return 2;
  Spread spread(place);
  const bool root = spread.root();
  InterruptGuard guard;
  bool interrupted = false;
  for (std::size_t i = 0; i < factories.size() && !interrupted; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    Ticker ticker(rows[i].label + ", " + a.method, a.runs > 0 ? 0 : config.budget.sim_steps, place.size, root);
    rows[i].e = ast::EstimateFailureProbability(factories[i], config, ticker.Hooks(&spread.processes));
    ticker.Stop();
    interrupted = rows[i].e.interrupted;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (root && !a.json) PrintEstimate(rows[i].label, rows[i].e, wall, layouts);
  }
  if (!root) return 0;
  // Interrupted: the table and chart hold the estimates finished, and the interrupted one.
  while (!rows.empty() && rows.back().e.method.empty()) rows.pop_back();
  std::ostringstream md;
  md << "| configuration | p | 95% interval | relative error | failures | simulator steps |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    md << "| " << r.label << (r.e.interrupted ? " (interrupted)" : "") << " | " << Fmt(r.e.p) << " | [" << Fmt(r.e.ci_low) << ", " << Fmt(r.e.ci_high) << "] | "
       << Fmt(r.e.rel_error) << " | " << r.e.failures << " | " << r.e.sim_steps << " |\n";
  if (!rows.empty()) md << "\np is " << rows.front().e.probability_of << ".\n";
  sim::BarChart chart;
  // The work each estimate was given: its runs when they were fixed, else its budget.
  const std::string work = a.runs > 0 ? std::to_string(a.runs) + " runs of " + std::to_string(a.particles) + " particles"
                                      : std::to_string(a.budget) + " simulator steps";
  chart.title = "P(failure), " + a.method + ", " + work + " each" +
                (layouts.size() > 1 ? ", over " + std::to_string(layouts.size()) + " layouts" : "") + ", 95% intervals";
  chart.y_label = "probability of failure";
  for (const auto& r : rows) chart.bars.push_back({r.label, r.e.p, r.e.ci_low, r.e.ci_high});
  sim::WriteChart(chart, a.out);
  if (!a.table.empty()) sim::WriteFileAtomic(a.table, [&](std::ostream& os) { os << md.str(); });
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows) {
      nlohmann::json e = ast::ToJson(r.e);
      e["configuration"] = r.label;
      e["layouts"] = layouts;
      j.push_back(e);
    }
    std::cout << nlohmann::json{{"estimates", j}, {"chart", a.out}}.dump() << '\n';
  } else {
    std::cout << md.str() << "chart: " << a.out << '\n';
  }
  if (interrupted) {
    std::fprintf(stderr, "mldm-ast: interrupted; the table and chart hold the %zu estimates begun\n", rows.size());
    return 130;
  }
  return 0;
}

}  // namespace mldm
