#include "app/common.h"

#include <csignal>
#include <cstdio>
#include <sys/ioctl.h>
#include <unistd.h>

#include "ast/plugin.h"
#include "ast/walk1d.h"
#include "search/configuration.h"
#include "search/plugin.h"
#include "sim/config.h"
#include "sim/input.h"
#include "sim/scenario.h"

namespace mldm {

std::atomic<bool> g_interrupted{false};

namespace {
extern "C" void OnAppInterrupt(int) { g_interrupted.store(true); }

}  // namespace

InterruptGuard::InterruptGuard() {
  g_interrupted = false;
  previous_int_ = std::signal(SIGINT, OnAppInterrupt);
  previous_term_ = std::signal(SIGTERM, OnAppInterrupt);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
}

Setup MakeSetup(const SystemArgs& a) {
  Setup s;
  const std::string kind = a.system.empty() ? "robot" : a.system;
  if (kind == "walk1d") {
    if (!a.scenario.empty()) throw sim::InputError("--scenario", "", a.scenario, "not with --system walk1d");
    if (!a.planner.empty()) throw sim::InputError("--planner", "", a.planner, "not with --system walk1d");
    ast::Walk1dParams params;
    sim::ConfigRegistry registry;
    ast::RegisterWalk1dParams(registry, params);
    ast::RegisterSolverConfig(registry, s.solver);
    if (!a.config.empty()) registry.Load(ReadConfigFile(a.config), a.config);
    for (const auto& set : a.sets) registry.Set(set);
    params.Validate();
    s.spec.kind = "walk1d";
    s.spec.configuration = search::Walk1dConfigurationJson(params);
    s.label = "walk1d";
    return s;
  }
  if (kind != "robot") {
    const ast::SystemKind* plugin = search::FindPluginSystem(kind);
    if (!plugin) {
      std::string why = "expected walk1d, robot, or a system of a plugin loaded with --plugin";
      const std::vector<std::string> loaded = search::PluginSystemNames();
      for (std::size_t i = 0; i < loaded.size(); ++i) why += (i ? ", " : " (loaded: ") + loaded[i];
      throw sim::InputError("--system", "", kind, loaded.empty() ? why : why + ")");
    }
    for (const auto& [option, value] : {std::pair{"--scenario", a.scenario}, std::pair{"--planner", a.planner}})
      if (!value.empty()) throw sim::InputError(option, "", value, "only for the robot, not with --system " + kind);
    // The plugin's parameters and the solver's, from the file and --set; then the spec keeps the
    // plugin's alone, every one of them.
    const std::shared_ptr<ast::SystemBuilder> builder = plugin->builder();
    if (!builder) throw sim::InputError("--system", "", kind, "its plugin's builder returned nothing");
    sim::ConfigRegistry registry;
    search::RegisterPluginParams(*builder, kind, registry);
    ast::RegisterSolverConfig(registry, s.solver);
    if (!a.config.empty()) registry.Load(ReadConfigFile(a.config), a.config);
    for (const auto& set : a.sets) registry.Set(set);
    builder->Check(a.config.empty() ? "--set" : a.config + " and --set");
    sim::ConfigRegistry own;
    search::RegisterPluginParams(*builder, kind, own);
    s.spec.kind = kind;
    s.spec.configuration = own.ToJson();
    s.label = kind;
    return s;
  }
  if (a.scenario.empty()) throw sim::InputError("--scenario", "", "", "give a scenario (or --system walk1d)");
  Configuration config;
  ast::RegisterSolverConfig(config.registry, s.solver);
  if (!a.planner.empty()) config.registry.Set("planner.kind=" + a.planner);
  config.Load(a.config, a.sets);
  const sim::ScenarioSpec scenario = sim::LoadScenario(a.scenario);
  s.spec = search::RobotSpecOf(scenario.source, config);
  s.label = (scenario.name.empty() ? a.scenario : scenario.name) + ", " + s.spec.planner;
  return s;
}

std::string DefaultStressSolver(const std::string& kind) {
  if (kind == "walk1d") return "cem";
  if (const ast::SystemKind* plugin = search::FindPluginSystem(kind); plugin && !plugin->solver.empty()) return plugin->solver;
  return "mcts";
}

std::string FormatLl(double ll) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", ll);
  return text;
}

StatusLine::StatusLine(double plain_s)
    : tty_(isatty(fileno(stderr)) != 0), interval_s_(tty_ ? 0.2 : plain_s), last_(std::chrono::steady_clock::now()) {}

bool StatusLine::Due() {
  const auto now = std::chrono::steady_clock::now();  // some 20 ns: little beside an iteration
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return false;
  last_ = now;
  return true;
}

void StatusLine::Print(const std::string& line, bool last) const {
  if (tty_) {
    // Cut to the terminal's width, so that the next line can overwrite this one in place.
    std::string shown = line;
    winsize ws{};
    if (!last && ioctl(fileno(stderr), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 10 && shown.size() >= ws.ws_col)
      shown = shown.substr(0, ws.ws_col - 4) + "...";
    std::fprintf(stderr, "\r%s\033[K%s", shown.c_str(), last ? "\n" : "");
  }
  else std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

}  // namespace mldm
