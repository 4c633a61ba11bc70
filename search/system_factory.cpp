#include "search/system_factory.h"

#include <cmath>

#include "planner/registry.h"
#include "search/plugin.h"
#include "search/robot_system.h"
#include "search/walk1d_system.h"
#include "sim/config.h"
#include "sim/input.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace mldm::search {

namespace {

std::string Number(double v) { return nlohmann::json(v).dump(); }

ast::Walk1dParams Walk1dFromJson(const nlohmann::json& configuration, const std::string& origin) {
  ast::Walk1dParams params;
  sim::ConfigRegistry registry;
  ast::RegisterWalk1dParams(registry, params);
  registry.Load(configuration, origin);
  if (!(std::fabs(params.start) < params.threshold))  // Walk1dParams::Validate, naming the file
    throw sim::InputError(origin, "start", Number(params.start),
                          "must be nearer to 0 than the threshold " + Number(params.threshold));
  return params;
}

void CheckKind(const SystemSpec& spec, const std::string& origin) {
  if (spec.kind == "walk1d" || spec.kind == "robot" || FindPluginSystem(spec.kind)) return;
  std::string why = "expected \"robot\", \"walk1d\" or a system of a plugin";
  const std::vector<std::string> loaded = PluginSystemNames();
  if (loaded.empty()) {
    why += " (none is loaded: load the one that registers it with --plugin)";
  } else {
    why += " loaded (";
    for (std::size_t i = 0; i < loaded.size(); ++i) why += (i ? ", " : "") + loaded[i];
    why += ")";
  }
  throw sim::InputError(origin, "system", "\"" + spec.kind + "\"", why);
}

}  // namespace

void AddSystemSpecJson(const SystemSpec& spec, nlohmann::json& into) {
  into["system"] = spec.kind;
  into["configuration"] = spec.configuration;
  if (spec.kind == "robot") {
    into["scenario"] = spec.scenario;
    into["planner"] = spec.planner;
  }
}

SystemSpec SystemSpecFromJson(const sim::JsonNode& n) {
  SystemSpec s;
  s.kind = n.At("system").String();
  const sim::JsonNode configuration = n.At("configuration");
  configuration.RequireObject();
  s.configuration = configuration.json();
  if (s.kind == "robot") {
    const sim::JsonNode scenario = n.At("scenario");
    scenario.RequireObject();
    s.scenario = scenario.json();
    const sim::JsonNode planner = n.At("planner");
    s.planner = planner.String();
    if (!planner::FindPlannerKind(s.planner)) planner.Fail("expected " + planner::PlannerKindList());
  } else {
    for (const char* robot_only : {"scenario", "planner"})
      if (n.Has(robot_only)) n.At(robot_only).Fail("only a robot system has this field");
  }
  return s;
}

nlohmann::json Walk1dConfigurationJson(const ast::Walk1dParams& params) {
  ast::Walk1dParams copy = params;
  sim::ConfigRegistry registry;
  ast::RegisterWalk1dParams(registry, copy);
  return registry.ToJson();
}

SystemFactory::SystemFactory(SystemSpec spec, const std::string& origin) : spec_(std::move(spec)) {
  CheckKind(spec_, origin);
  if (spec_.kind == "walk1d") {
    walk_ = Walk1dFromJson(spec_.configuration, origin + ": configuration");
    return;
  }
  if (spec_.kind != "robot") {
    plugin_ = std::make_unique<const PluginSystemFactory>(spec_.kind, spec_.configuration, origin + ": configuration");
    return;
  }
  auto config = std::make_unique<RobotSystemConfig>(RobotConfigFromSpec(spec_, origin));
  world_ = std::make_shared<const sim::World>(sim::ScenarioFromSource(spec_.scenario, origin + ": scenario"), config->sim);
  robot_ = std::move(config);
}

SystemFactory::~SystemFactory() = default;

std::unique_ptr<System> SystemFactory::Make() const {
  if (spec_.kind == "walk1d") return std::make_unique<Walk1dSystem>(walk_);
  if (plugin_) return plugin_->Make();
  return std::make_unique<RobotSystem>(world_, *robot_);
}

std::unique_ptr<System> MakeSystem(const SystemSpec& spec, const std::string& origin) {
  return SystemFactory(spec, origin).Make();
}

void ValidateSystemSpec(const SystemSpec& spec, const std::string& origin) {
  CheckKind(spec, origin);
  if (spec.kind == "walk1d") {
    Walk1dFromJson(spec.configuration, origin + ": configuration");
    return;
  }
  if (spec.kind != "robot") {
    PluginSystemFactory(spec.kind, spec.configuration, origin + ": configuration");
    return;
  }
  RobotConfigFromSpec(spec, origin);
  sim::ScenarioFromSource(spec.scenario, origin + ": scenario");
}

}  // namespace mldm::search
