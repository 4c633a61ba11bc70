#include "app/common.h"

#include <csignal>
#include <cstdio>
#include <sys/ioctl.h>
#include <unistd.h>

#include "ast/walk1d.h"
#include "search/configuration.h"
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
  if (kind != "robot") throw sim::InputError("--system", "", kind, "expected walk1d or robot");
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
