// The robot half of search/system_factory.h: a robot's spec from a Configuration, and the
// Configuration back from its spec (the registry JSON, with planner.kind = spec.planner).
#include "search/configuration.h"
#include "search/robot_system.h"
#include "search/system_factory.h"
#include "sim/input.h"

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

}  // namespace mldm::search
