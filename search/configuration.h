/// @file
/// The whole configuration of a run: simulator and planner parameters, from their defaults, a
/// configuration file (mldm-ast/config@1, docs/CONFIG.md), then --set overrides.
#pragma once

#include <string>
#include <vector>

#include "planner/planner.h"
#include "search/robot_system.h"
#include "sim/config.h"
#include "sim/input.h"
#include "sim/params.h"

namespace mldm {

inline constexpr const char* kConfigFormat = "mldm-ast/config@1";

/// A configuration file's parameters (nested by dotted keys), its format checked and removed:
/// an InputError naming the file and "format" otherwise.
inline nlohmann::json ReadConfigFile(const std::string& file) {
  nlohmann::json doc = sim::ReadJsonFile(file);
  const sim::JsonNode root(doc, file);
  root.RequireObject();
  if (!root.Has("format") || root.At("format").String() != kConfigFormat)
    throw sim::InputError(file, "format", root.Has("format") ? root.At("format").ValueText() : "",
                          std::string("expected \"") + kConfigFormat + "\"");
  doc.erase("format");
  return doc;
}

/// The whole configuration: simulator, planner, disturbance-model and stress parameters, from
/// defaults, a file, then --set.
struct Configuration {
  search::RobotSystemConfig robot;
  sim::SimParams& sim = robot.sim;
  planner::PlannerConfig& planner = robot.planner;
  sim::ConfigRegistry registry;
  Configuration() {
    sim::RegisterSimParams(registry, sim);
    planner::RegisterPlannerConfig(registry, planner);
    search::RegisterDisturbanceParams(registry, robot.disturbance);
    search::RegisterStressParams(registry, robot.stress);
  }
  Configuration(const Configuration&) = delete;
  void Load(const std::string& file, const std::vector<std::string>& sets) {
    if (!file.empty()) registry.Load(ReadConfigFile(file), file);
    for (const auto& s : sets) registry.Set(s);
    sim.Validate();
  }
};

}  // namespace mldm
