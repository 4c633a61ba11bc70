// The robot half of search/case.h: a RobotSystem rebuilt from a scenario source and the
// registry JSON of a Configuration.
#include <memory>

#include "search/case.h"
#include "search/configuration.h"
#include "search/robot_system.h"
#include "sim/input.h"
#include "sim/scenario.h"

namespace mldm::search {

SystemSpec RobotSpecOf(const nlohmann::json& scenario_source, const mldm::Configuration& config) {
  SystemSpec spec;
  spec.kind = "robot";
  spec.scenario = scenario_source;
  spec.planner = config.planner.kind;
  spec.configuration = config.registry.ToJson();
  spec.configuration.erase("ast");
  return spec;
}

namespace {

RobotSystemConfig RobotConfigFromSpec(const SystemSpec& spec, const std::string& origin) {
  Configuration config;
  config.registry.Load(spec.configuration, origin + ": configuration");
  const nlohmann::json& c = spec.configuration;
  const bool names_kind = c.contains("planner") && c["planner"].is_object() && c["planner"].contains("kind");
  if (names_kind && config.planner.kind != spec.planner)
    throw sim::InputError(origin, "planner", "\"" + spec.planner + "\"",
                          "differs from the configuration's planner.kind \"" + config.planner.kind + "\"");
  if (!names_kind) config.registry.Set("planner.kind=" + spec.planner);
  config.sim.Validate();
  return config.robot;
}

}  // namespace

void ValidateRobotSpec(const SystemSpec& spec, const std::string& origin) {
  RobotConfigFromSpec(spec, origin);
  sim::ScenarioFromSource(spec.scenario, origin + ": scenario");
}

std::unique_ptr<System> MakeRobotSystem(const SystemSpec& spec, const std::string& origin) {
  const RobotSystemConfig config = RobotConfigFromSpec(spec, origin);
  return std::make_unique<RobotSystem>(sim::ScenarioFromSource(spec.scenario, origin + ": scenario"), config);
}

}  // namespace mldm::search
