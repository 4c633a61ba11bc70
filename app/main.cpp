// mldm-ast: the command line. Subcommands: explore (run one episode), render (draw a scenario,
// an episode or a case), scenario (describe or export a scenario), evaluate (the planner
// comparison), config, stress (search for failures, write cases), replay (check a case),
// stress-compare (the solvers' progress over seeds), search (a campaign of many searches),
// regress (the regression suite of cases), estimate and compare (failure probabilities).
// Bad input: one line, exit 2.
#include <chrono>
#include <filesystem>
#include <functional>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "planner/controller.h"
#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "planner/registry.h"
#include "planner/stillness.h"
#include "sim/config.h"
#include "sim/episode_log.h"
#include "sim/input.h"
#include "sim/render.h"
#include "sim/world.h"
#include "search/case.h"
#include "search/configuration.h"
#include "search/viewer.h"
#include "app/estimate.h"
#include "app/evaluate.h"
#include "app/search.h"
#include "app/stress.h"
#include "app/regress.h"
#include "search/plugin.h"

namespace {

using namespace mldm;

std::vector<sim::Vec2> ParseWaypoints(const std::string& text) {
  std::vector<sim::Vec2> pts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    double x, y;
    char comma, extra;
    std::stringstream is(item);
    if (!(is >> x >> comma >> y) || comma != ',' || (is >> extra) || !std::isfinite(x) || !std::isfinite(y))
      throw sim::InputError("--waypoints", "", item, "expected x,y;x,y;...");
    pts.push_back({x, y});
  }
  if (pts.empty()) throw sim::InputError("--waypoints", "", text, "no waypoints given");
  return pts;
}

struct ExploreArgs {
  std::string scenario;
  std::uint64_t seed = 1;
  double minutes = 20.0;
  std::string log;
  std::string planner;  // empty: the configuration's planner.kind
  std::string waypoints;
  std::string config;
  std::vector<std::string> sets;
  bool json = false;
};


int Explore(const ExploreArgs& a) {
  if (!(a.minutes > 0.0) || !std::isfinite(a.minutes) || a.minutes > 24 * 60)
    throw sim::InputError("--minutes", "", std::to_string(a.minutes), "must be in (0, 1440]");
  Configuration config;
  if (!a.planner.empty() && a.planner != "wander" && a.planner != "waypoints") config.registry.Set("planner.kind=" + a.planner);
  config.Load(a.config, a.sets);
  const sim::World world(sim::LoadScenario(a.scenario), config.sim);
  std::unique_ptr<planner::Controller> controller;
  planner::Planner* stack = nullptr;
  if (a.planner == "wander") {
    controller = std::make_unique<planner::WanderController>(a.seed, world.params().robot);
  } else if (a.planner == "waypoints") {
    controller = std::make_unique<planner::WaypointController>(ParseWaypoints(a.waypoints), world.params().robot);
  } else {
    auto p = std::make_unique<planner::Planner>(config.planner, world, a.seed);
    stack = p.get();
    controller = std::move(p);
  }

  std::optional<planner::StillnessMonitor> still;
  if (stack) still.emplace(*stack);
  const auto t0 = std::chrono::steady_clock::now();
  planner::EpisodeRun run = planner::RunEpisode(world, *controller, a.seed, a.minutes * 60.0, !a.log.empty(),
                                                still ? &*still : nullptr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = planner::EpisodeSummary(world, run.final_state);
  summary["planner"] = controller->name();
  if (stack) {
    summary["switches"] = {{"local_to_global", stack->switches_local_to_global()},
                           {"global_to_local", stack->switches_global_to_local()},
                           {"undone_within_5s", stack->switches_undone()}};
    summary["cycles"] = stack->cycles();
    // The longest stretch standing within 0.3 m of one spot with frontiers left (a freeze: > 60 s).
    summary["longest_still"] = {{"seconds", still->longest_s()}, {"from_s", still->longest_from_s()},
                                {"x", still->longest_at().x}, {"y", still->longest_at().y}};
  }
  summary["wall_seconds"] = wall;
  summary["real_time_factor"] = wall > 0 ? summary["sim_seconds"].get<double>() / wall : 0.0;
  if (!a.log.empty()) {
    run.log.summary = summary;
    sim::WriteEpisodeLog(a.log, run.log);
    summary["log"] = a.log;
  }
  if (a.json) {
    std::cout << summary.dump() << '\n';
  } else {
    const auto& s = run.final_state;
    std::printf("%s, seed %llu, %s: %.0f s simulated in %.3f s wall\n", world.scenario().name.c_str(),
                static_cast<unsigned long long>(a.seed), controller->name().c_str(), s.time_s(world), wall);
    std::printf("covered %.1f m2 of %.1f m2 free (%.1f m2/min), drove %.1f m\n", s.coverage.CoveredM2(), world.FreeAreaM2(),
                summary["rate_m2_per_min"].get<double>(), s.distance_m);
    std::printf("events: %zu", s.events.size());
    for (const auto& e : s.events) std::printf("  [%s at %.1f s, (%.1f, %.1f)]", sim::EventName(e.kind), e.time_s, e.where.x, e.where.y);
    std::printf("\n");
    if (stack)
      std::printf("longest still with frontiers left: %.0f s (from %.0f s, at %.1f, %.1f)\n", still->longest_s(),
                  still->longest_from_s(), still->longest_at().x, still->longest_at().y);
    if (!a.log.empty()) std::printf("log: %s\n", a.log.c_str());
  }
  return 0;
}

void ApplyRenderOptions(sim::RenderOptions& opts, const std::string& region, double at_s) {
  if (!std::isfinite(at_s)) throw sim::InputError("--at", "", std::to_string(at_s), "must be a finite time in seconds");
  opts.at_s = at_s;
  if (!region.empty()) {
    double v[4];
    char c1, c2, c3, extra;
    std::stringstream is(region);
    if (!(is >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' || c3 != ',' || (is >> extra) ||
        !(v[2] > v[0] && v[3] > v[1]))
      throw sim::InputError("--region", "", region, "expected x0,y0,x1,y1 with x1 > x0 and y1 > y0");
    opts.region_lo = {v[0], v[1]};
    opts.region_hi = {v[2], v[3]};
  }
}

int Render(const std::string& scenario, const std::string& log_path, const std::string& out, const std::string& title,
           const std::string& region, double at_s) {
  std::optional<sim::EpisodeLog> log;
  sim::ScenarioSpec spec;
  if (!log_path.empty() && LooksLikeCase(log_path)) {
    sim::RenderOptions opts;
    opts.title = title;
    ApplyRenderOptions(opts, region, at_s);
    return RenderCase(log_path, out, opts);
  }
  if (!log_path.empty()) {
    log = sim::ReadEpisodeLog(log_path);
    spec = sim::ScenarioFromSource(log->scenario_source, log_path + ": scenario");
  } else if (!scenario.empty()) {
    spec = sim::LoadScenario(scenario);
  } else {
    throw sim::InputError("render", "", "", "give --scenario or --log (or a log file as the argument)");
  }
  sim::RenderOptions opts;
  opts.title = title;
  ApplyRenderOptions(opts, region, at_s);
  const sim::World world(std::move(spec), sim::SimParams{});
  sim::Render(world, log ? &*log : nullptr, out, opts);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int Scenario(const std::string& scenario, const std::string& out, bool json) {
  const sim::World world(sim::LoadScenario(scenario), sim::SimParams{});
  const auto& sc = world.scenario();
  const nlohmann::json info = {{"name", sc.name},
                               {"bounds", {{"min", {sc.bounds_min.x, sc.bounds_min.y}}, {"max", {sc.bounds_max.x, sc.bounds_max.y}}}},
                               {"start", {sc.start.x, sc.start.y, sc.start.theta}},
                               {"walls", sc.walls.size()},
                               {"obstacles", sc.obstacles.size()},
                               {"fences", sc.fences.size()},
                               {"terrain_regions", sc.terrain.size()},
                               {"lethal_cells", world.terrain().LethalCellCount()},
                               {"free_area_m2", world.FreeAreaM2()},
                               {"stated_free_area_m2", sc.stated_free_area_m2}};
  if (!out.empty()) {
    sim::WriteFileAtomic(out, [&](std::ostream& os) { os << sim::ScenarioToJson(sc).dump(1) << '\n'; });
  }
  if (json) std::cout << info.dump() << '\n';
  else std::cout << info.dump(2) << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mldm-ast: adaptive stress testing of a risk-aware exploration planner (see docs/USAGE.md)", "mldm-ast"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mldm-ast 0.1.0");

  ExploreArgs ex;
  auto* explore = app.add_subcommand("explore", "Run one exploration episode and report its coverage and events");
  explore->add_option("--scenario", ex.scenario, "subway | maze | cave | NAME:SEED | path to a scenario JSON or a map_server map YAML")->required();
  explore->add_option("--seed", ex.seed, "Episode seed (all noise derives from it)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  explore->add_option("--minutes", ex.minutes, "Simulated minutes")->capture_default_str();
  explore->add_option("--log", ex.log, "Write the episode log (JSON Lines) here, for render");
  std::vector<std::string> drivers = planner::PlannerKindNames();
  drivers.insert(drivers.end(), {"wander", "waypoints"});
  explore->add_option("--planner", ex.planner, planner::PlannerKindChoices() + ", or the simple drivers wander | waypoints (default: the configuration's planner.kind, mldm)")
      ->check(CLI::IsMember(drivers));
  explore->add_option("--waypoints", ex.waypoints, "For --planner waypoints: \"x,y;x,y;...\"");
  explore->add_option("--config", ex.config, "Configuration file (mldm-ast/config@1, docs/CONFIG.md)");
  explore->add_option("--set", ex.sets, "Override one parameter: key=value (repeatable)");
  explore->add_flag("--json", ex.json, "Print one JSON object");

  std::string r_scenario, r_log, r_out, r_title, r_region;
  double r_at = -1.0;
  auto* render = app.add_subcommand("render", "Draw a scenario, or an episode from its log, to PNG or SVG");
  render->add_option("log", r_log, "An episode log (same as --log), or a case file written by stress");
  render->add_option("--log", r_log, "An episode log written by explore --log");
  render->add_option("--scenario", r_scenario, "Draw this scenario alone (no log)");
  render->add_option("--out,-o", r_out, "Output picture (.png or .svg)")->required();
  render->add_option("--title", r_title, "Title above the map");
  render->add_option("--region", r_region, "Zoom: draw only x0,y0,x1,y1 (metres)");
  render->add_option("--at", r_at, "Draw the episode up to this time (s), with the planner's decision then");

  std::string v_case, v_out;
  auto* view = app.add_subcommand("view", "Write a robot case's episode viewer: one self-contained HTML page to play it back");
  view->add_option("case", v_case, "A robot case file (mldm-ast/case@1)")->required();
  view->add_option("--out,-o", v_out, "The page to write (.html)")->required();

  std::string s_scenario, s_out;
  bool s_json = false;
  auto* scenario = app.add_subcommand("scenario", "Describe a scenario; optionally write its expanded geometry as JSON");
  scenario->add_option("scenario", s_scenario, "subway | maze | cave | NAME:SEED | path to a scenario JSON or a map_server map YAML")->required();
  scenario->add_option("--out,-o", s_out, "Write the expanded scenario (mldm-ast/scenario@1) here");
  scenario->add_flag("--json", s_json, "Print one JSON line");

  EvaluateArgs ev;
  auto* evaluate = app.add_subcommand("evaluate", "Run every planner on every scenario over several seeds: the paper's table and coverage curves");
  evaluate->add_option("--scenarios", ev.scenarios, "Scenarios (comma-separated)")->delimiter(',')->capture_default_str();
  evaluate->add_option("--planners", ev.planners, "Planners (comma-separated)")->delimiter(',')->capture_default_str();
  evaluate->add_option("--seeds", ev.seeds, "Episode seeds (comma-separated)")->delimiter(',')->capture_default_str();
  evaluate->add_option("--layouts", ev.layouts, "Generated layouts per family (subway, maze, cave: generator seeds 1..N); intervals over the layouts")
      ->capture_default_str();
  evaluate->add_option("--minutes", ev.minutes, "Simulated minutes per episode")->capture_default_str();
  evaluate->add_option("--sample", ev.sample_s, "Seconds between points of the coverage curves")->capture_default_str();
  evaluate->add_option("--threads", ev.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 4096))->capture_default_str();
  evaluate->add_option("--config", ev.config, "Configuration file (mldm-ast/config@1)");
  evaluate->add_option("--set", ev.sets, "Override one parameter: key=value (repeatable)");
  evaluate->add_option("--out,-o", ev.out, "Output directory: table.md, evaluation.json, coverage-SCENARIO.png")->required();
  evaluate->add_flag("--json", ev.json, "Print one JSON object");

  StressArgs st;
  auto* stress = app.add_subcommand("stress", "Search a system for its most likely failures and write each as a case file");
  auto add_system = [](CLI::App* cmd, SystemArgs& a) {
    cmd->add_option("--system", a.system, "walk1d, robot (the default, with --scenario and --planner), or a system of a --plugin");
    cmd->add_option("--scenario", a.scenario, "subway | maze | cave | NAME:SEED | path to a scenario JSON or a map_server map YAML");
    cmd->add_option("--planner", a.planner, planner::PlannerKindChoices() + " (default: the configuration's planner.kind, mldm)")
        ->check(CLI::IsMember(planner::PlannerKindNames()));
    cmd->add_option("--config", a.config, "Configuration file (mldm-ast/config@1); may hold ast.* keys, and walk1d's");
    cmd->add_option("--set", a.sets, "Override one parameter: key=value (repeatable; ast.* for the solver, start= etc. for walk1d)");
  };
  add_system(stress, st);
  stress->add_option("--solver", st.solver, "mcts | random | cem (default: cem on walk1d, mcts on the robot, a plugin's choice or mcts)")
      ->check(CLI::IsMember({"mcts", "random", "cem"}));
  stress->add_option("--iterations", st.iterations, "Budget: iterations (episodes)");
  stress->add_option("--seconds", st.seconds, "Budget: wall-clock seconds (not repeatable)");
  stress->add_option("--steps", st.steps, "Budget: simulator steps");
  stress->add_option("--seed", st.seed, "The solver's seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  stress->add_option("--reset-seed", st.reset_seed, "The system's seed (its own noise)")->check(CLI::NonNegativeNumber)->capture_default_str();
  stress->add_option("--out,-o", st.out, "Output directory: case-NNN-KIND.json and summary.json")->required();
  stress->add_flag("--json", st.json, "Print one JSON object");

  std::string rp_case;
  bool rp_json = false;
  auto* replay = app.add_subcommand("replay", "Re-run a case: exit 0 if its outcome and fingerprint match, 1 (with what differs) if not");
  replay->add_option("case", rp_case, "A case file (mldm-ast/case@1)")->required();
  replay->add_flag("--json", rp_json, "Print one JSON object");

  CompareArgs cmp;
  auto* compare = app.add_subcommand("stress-compare", "Best failure log-likelihood against simulator steps for several solvers and seeds: chart and table");
  add_system(compare, cmp);
  compare->add_option("--solvers", cmp.solvers, "Solvers (comma-separated)")->delimiter(',')->capture_default_str();
  compare->add_option("--seeds", cmp.seeds, "Solver seeds (comma-separated)")->delimiter(',')->capture_default_str();
  compare->add_option("--steps", cmp.steps, "Simulator-step budget of each search")->capture_default_str();
  compare->add_option("--reset-seed", cmp.reset_seed, "The system's seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  compare->add_option("--out,-o", cmp.out, "The chart (.png or .svg)")->required();
  compare->add_option("--table", cmp.table, "Also write the Markdown table here");
  compare->add_flag("--json", cmp.json, "Print one JSON object");

  SearchArgs se;
  auto* search_cmd = app.add_subcommand(
      "search", "A failure-search campaign: many solver runs from one master seed, in parallel, clustered, checkpointed, with a report");
  add_system(search_cmd, se);
  search_cmd->add_option("--solver", se.solver, "mcts | random | cem (default mcts)")->check(CLI::IsMember({"mcts", "random", "cem"}));
  search_cmd->add_option("--iterations", se.iterations, "Budget: iterations in all (repeatable: the same clusters whatever --threads)");
  search_cmd->add_option("--hours", se.hours, "Budget: start trees until this much wall-clock time has passed");
  search_cmd->add_option("--tree-iterations", se.tree_iterations, "Iterations of each tree (default 100 on the robot, 1000 on walk1d)");
  search_cmd->add_option("--cell", se.cell, "Clusters' grid cell (default 5 m on the robot, 1 on walk1d)");
  search_cmd->add_option("--threads", se.threads, "Worker threads (0: all cores)")->capture_default_str();
  search_cmd->add_option_function<std::uint64_t>("--seed", [&se](const std::uint64_t& v) { se.seed = v; se.seed_given = true; },
                                                 "Master seed (default 1): every tree's seed is split from it");
  search_cmd->add_option_function<std::uint64_t>("--reset-seed", [&se](const std::uint64_t& v) { se.reset_seed = v; se.reset_seed_given = true; },
                                                 "The system's seed, the same for every tree (default 1)");
  search_cmd->add_option("--out,-o", se.out, "The campaign directory: checkpoint.json, cases/, pictures/, report.md, report.json");
  search_cmd->add_option("--resume", se.resume, "Continue the campaign in this directory from its checkpoint");
  search_cmd->add_option("--checkpoint-every", se.checkpoint_s, "Seconds between checkpoints")->capture_default_str();
  search_cmd->add_option("--pictures", se.pictures, "Draw only the pictures of this many clusters, the most likely (default: all)");
  search_cmd->add_flag("--json", se.json, "Print one JSON object");

  EstimateArgs es;
  // What an estimate is over, and splitting's runs: the same for estimate and compare.
  auto add_population = [](CLI::App* cmd, std::optional<std::uint64_t>& reset_seed, int& layouts, int& runs) {
    cmd->add_option("--reset-seed", reset_seed, "Condition on this system seed (default: a seed per episode, marginal over the system's own noise)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--layouts", layouts, "Over this many layouts of the --scenario family (FAMILY: 1..N, FAMILY:S: S..S+N-1), drawn per episode")
        ->check(CLI::Range(1, 1000))->capture_default_str();
    cmd->add_option("--runs", runs, "ams: splitting runs (default 0: from a pilot, as many as the budget pays for)")
        ->check(CLI::Range(0, 1000000))->capture_default_str();
  };
  auto* estimate = app.add_subcommand("estimate", "Estimate the probability of failure under the nominal disturbances, with a 95% interval");
  add_system(estimate, es);
  estimate->add_option("--method", es.method, "mc | is | ams")->check(CLI::IsMember({"mc", "is", "ams"}))->capture_default_str();
  estimate->add_option("--steps,--budget", es.budget, "Budget: simulator steps to spend, every stage included (--budget: the older name)")->capture_default_str();
  estimate->add_option("--seed", es.seed, "The estimator's seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  add_population(estimate, es.reset_seed, es.layouts, es.runs);
  estimate->add_option("--threads", es.threads, "Worker threads (0: all cores; the result does not depend on it)")->capture_default_str();
  estimate->add_option("--particles", es.particles, "ams: particles per splitting run")->capture_default_str();
  estimate->add_option("--population", es.population, "is: episodes per cross-entropy iteration")->capture_default_str();
  estimate->add_option("--repeat", es.repeat, "Run this many estimates (seeds seed, seed + 1, ...): relative RMSE and coverage");
  estimate->add_flag("--exact", es.exact, "walk1d: compare with the exact probability");
  estimate->add_flag("--json", es.json, "Print one JSON object");
  estimate->add_option("--checkpoint", es.checkpoint, "Write a checkpoint of the estimate to this new file as it goes (resume it with --resume)");
  estimate->add_option("--resume", es.resume, "Continue the estimate in this checkpoint: the same result as straight through");
  estimate->add_option("--checkpoint-every", es.checkpoint_s, "Seconds between checkpoints")->capture_default_str();

  CompareConfigsArgs cc;
  auto* compare_cfg = app.add_subcommand("compare", "Estimate P(failure) for several configurations with the same budget: table and bar chart");
  compare_cfg->add_option("configs", cc.configs, "Configuration files (mldm-ast/config@1), or key=value,key=value")->required();
  compare_cfg->add_option("--system", cc.system, "walk1d, robot (the default), or a system of a --plugin");
  compare_cfg->add_option("--scenario", cc.scenario, "subway | maze | cave | NAME:SEED | path to a scenario JSON or a map_server map YAML");
  compare_cfg->add_option("--planner", cc.planner, planner::PlannerKindChoices() + " (a configuration may set planner.kind instead)")
      ->check(CLI::IsMember(planner::PlannerKindNames()));
  compare_cfg->add_option("--set", cc.sets, "key=value for every configuration (repeatable), before its own");
  compare_cfg->add_option("--method", cc.method, "mc | is | ams")->check(CLI::IsMember({"mc", "is", "ams"}))->capture_default_str();
  compare_cfg->add_option("--steps,--budget", cc.budget, "Budget: simulator steps per configuration (--budget: the older name)")->capture_default_str();
  compare_cfg->add_option("--seed", cc.seed, "The estimator's seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  add_population(compare_cfg, cc.reset_seed, cc.layouts, cc.runs);
  compare_cfg->add_option("--threads", cc.threads, "Worker threads (0: all cores)")->capture_default_str();
  compare_cfg->add_option("--particles", cc.particles, "ams: particles per run")->capture_default_str();
  compare_cfg->add_option("--population", cc.population, "is: cross-entropy population")->capture_default_str();
  compare_cfg->add_option("--out,-o", cc.out, "The bar chart (.png or .svg)")->required();
  compare_cfg->add_option("--table", cc.table, "Also write the Markdown table here");
  compare_cfg->add_flag("--json", cc.json, "Print one JSON object");

  CLI::App* regress = nullptr;
  const std::function<int()> run_regress = AddRegressCommand(app, regress);

  bool c_markdown = false;
  auto* config_cmd = app.add_subcommand("config", "Print every parameter with its default: a configuration file to start from");
  config_cmd->add_flag("--markdown", c_markdown, "Print the parameter table of docs/CONFIG.md instead");

  // User systems: every command that takes --system or reads cases takes --plugin (repeatable).
  std::vector<std::string> plugins;
  for (CLI::App* cmd : {stress, replay, compare, search_cmd, estimate, compare_cfg, regress, render})
    // One file an occurrence, so that `--plugin P CASE` leaves CASE to the command.
    cmd->add_option("--plugin", plugins, "Load the systems of this plugin (a shared library, ast/plugin.h; repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  // regress's own commands (regress check CASE --plugin P) pass it on to regress.
  for (CLI::App* sub : regress->get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::cerr << "mldm-ast: " << msg << " (see --help)\n";
    return 2;
  }
  try {
    for (const std::string& p : plugins) search::LoadPlugin(p);
    if (explore->parsed()) return Explore(ex);
    if (evaluate->parsed()) return Evaluate(ev);
    if (stress->parsed()) return Stress(st);
    if (replay->parsed()) return ReplayCaseCommand(rp_case, rp_json);
    if (compare->parsed()) return StressCompare(cmp);
    if (regress->parsed()) return run_regress();
    if (search_cmd->parsed()) return Search(se);

    if (estimate->parsed()) {
      for (const char* o : {"--system", "--scenario", "--planner", "--config", "--set", "--method", "--steps", "--budget", "--seed", "--reset-seed",
                            "--layouts", "--runs", "--particles", "--population", "--repeat", "--exact"})
        if (estimate->count(o) > 0) es.given.push_back(o);
      return EstimateCommand(es);
    }
    if (compare_cfg->parsed()) return CompareCommand(cc);
    if (render->parsed()) return Render(r_scenario, r_log, r_out, r_title, r_region, r_at);
    if (scenario->parsed()) return Scenario(s_scenario, s_out, s_json);
    if (view->parsed()) {
      const search::Case c = search::ReadCase(v_case);
      const nlohmann::json episode = search::EpisodeViewData(c, v_case);
      const std::string name = std::filesystem::path(v_case).stem().string();
      search::WriteViewerPage(v_out, name, {{{{"case", name}, {"kind", c.trace.event_kind}}, episode}});
      std::printf("wrote %s\n", v_out.c_str());
      return 0;
    }
    if (config_cmd->parsed()) {
      Configuration defaults;
      if (c_markdown) {
        std::cout << defaults.registry.MarkdownTable();
      } else {
        nlohmann::json doc = defaults.registry.ToJson();
        doc["format"] = kConfigFormat;
        std::cout << doc.dump(2) << '\n';
      }
      return 0;
    }
  } catch (const sim::InputError& e) {
    std::cerr << "mldm-ast: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mldm-ast: internal error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
