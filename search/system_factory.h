/// @file
/// What a system under stress is built from (SystemSpec, as case files and checkpoints keep it),
/// and the factory that builds its systems: the spec is read and checked once, and every robot
/// system of a campaign or an estimate (one per worker thread) shares one World, built once and
/// immutable, read-only across threads.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "ast/walk1d.h"
#include "search/system.h"

namespace mldm {
struct Configuration;  ///< search/configuration.h
}

namespace mldm::sim {
class World;
class JsonNode;
}

namespace mldm::search {

struct RobotSystemConfig;    ///< search/robot_system.h
class PluginSystemFactory;  ///< search/plugin.h

/// What a system is built from.
struct SystemSpec {
  std::string kind = "walk1d";  ///< "robot", "walk1d", or the name of a plugin's system (search/plugin.h)
  nlohmann::json scenario;      ///< robot: the scenario's source JSON (sim::ScenarioSpec::source)
  std::string planner;          ///< robot: the planner (planner.kind), a kind of planner/registry.h
  /// robot: the registry JSON of mldm::Configuration (nested by dotted keys, without "format");
  /// walk1d: its parameters {"start", "threshold", "horizon", "sigma"}; a plugin's system: the
  /// parameters its SystemBuilder registers. Keys left out take their
  /// defaults; unknown keys and bad values are sim::InputErrors.
  nlohmann::json configuration = nlohmann::json::object();
};

/// A spec as case files, campaign checkpoints and estimate checkpoints keep it, written into the
/// object `into`: "system" (the kind), "configuration" and, for the robot, "scenario" and "planner".
void AddSystemSpecJson(const SystemSpec& spec, nlohmann::json& into);
/// Reads those fields of the object `n` (its other fields are the caller's to read and allow):
/// the robot's two are required, and refused for any other kind, and the planner must be one of
/// planner/registry.h. Only the form is checked here; the kind and what the spec describes are
/// checked by ValidateSystemSpec or SystemFactory.
SystemSpec SystemSpecFromJson(const sim::JsonNode& n);

/// The spec of the robot on `scenario` with `config` (its planner.kind and every parameter;
/// the solver's ast.* keys, if registered, left out: they are not the system's).
SystemSpec RobotSpecOf(const nlohmann::json& scenario_source, const mldm::Configuration& config);

/// The configuration JSON a SystemSpec keeps for a system built from these parameters: every
/// key, so that a case does not depend on later changes of defaults.
nlohmann::json Walk1dConfigurationJson(const ast::Walk1dParams& params);

class SystemFactory {
 public:
  /// Reads and checks the spec: a Walk1dSystem's parameters, or a RobotSystem's scenario
  /// (sim::ScenarioFromSource, and its World built here) and Configuration (loaded from
  /// `spec.configuration` with planner.kind = spec.planner). Bad content is a sim::InputError
  /// naming `origin` and the field.
  SystemFactory(SystemSpec spec, const std::string& origin);
  ~SystemFactory();
  SystemFactory(const SystemFactory&) = delete;
  SystemFactory& operator=(const SystemFactory&) = delete;

  /// A fresh system of the spec, reset with seed 0; safe to call from several threads at once.
  std::unique_ptr<System> Make() const;
  const SystemSpec& spec() const { return spec_; }

 private:
  SystemSpec spec_;
  ast::Walk1dParams walk_;
  std::shared_ptr<const sim::World> world_;          ///< robot
  std::unique_ptr<const RobotSystemConfig> robot_;  ///< robot
  std::unique_ptr<const PluginSystemFactory> plugin_;  ///< a plugin's system
};

/// A system of the spec: SystemFactory(spec, origin).Make(), for one system alone.
std::unique_ptr<System> MakeSystem(const SystemSpec& spec, const std::string& origin);
/// Checks a spec as SystemFactory reads it, without building the world (sim::InputError naming
/// `origin` and the field).
void ValidateSystemSpec(const SystemSpec& spec, const std::string& origin);

/// The robot half of the factory (search/robot_spec.cpp): the configuration a robot spec
/// describes, checked.
RobotSystemConfig RobotConfigFromSpec(const SystemSpec& spec, const std::string& origin);

}  // namespace mldm::search
