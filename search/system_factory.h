// What a system under stress is built from (SystemSpec, as case files and checkpoints keep it),
// and the factory that builds its systems: the spec is read and checked once, and every robot
// system of a campaign or an estimate (one per worker thread) shares one World, built once and
// immutable, read-only across threads.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "ast/walk1d.h"
#include "search/system.h"

namespace mldm {
struct Configuration;  // search/configuration.h
}

namespace mldm::sim {
class World;
}

namespace mldm::search {

struct RobotSystemConfig;  // search/robot_system.h

// What a system is built from.
struct SystemSpec {
  std::string kind = "walk1d";  // "robot" or "walk1d"
  nlohmann::json scenario;      // robot: the scenario's source JSON (sim::ScenarioSpec::source)
  std::string planner;          // robot: the planner (planner.kind), a kind of planner/registry.h
  // robot: the registry JSON of mldm::Configuration (nested by dotted keys, without "format");
  // walk1d: its parameters {"start", "threshold", "horizon", "sigma"}. Keys left out take their
  // defaults; unknown keys and bad values are sim::InputErrors.
  nlohmann::json configuration = nlohmann::json::object();
};

// The spec of the robot on `scenario` with `config` (its planner.kind and every parameter;
// the solver's ast.* keys, if registered, left out: they are not the system's).
SystemSpec RobotSpecOf(const nlohmann::json& scenario_source, const mldm::Configuration& config);

// The configuration JSON a SystemSpec keeps for a system built from these parameters: every
// key, so that a case does not depend on later changes of defaults.
nlohmann::json Walk1dConfigurationJson(const ast::Walk1dParams& params);

class SystemFactory {
 public:
  // Reads and checks the spec: a Walk1dSystem's parameters, or a RobotSystem's scenario
  // (sim::ScenarioFromSource, and its World built here) and Configuration (loaded from
  // `spec.configuration` with planner.kind = spec.planner). Bad content is a sim::InputError
  // naming `origin` and the field.
  SystemFactory(SystemSpec spec, const std::string& origin);
  ~SystemFactory();
  SystemFactory(const SystemFactory&) = delete;
  SystemFactory& operator=(const SystemFactory&) = delete;

  // A fresh system of the spec, reset with seed 0; safe to call from several threads at once.
  std::unique_ptr<System> Make() const;
  const SystemSpec& spec() const { return spec_; }

 private:
  SystemSpec spec_;
  ast::Walk1dParams walk_;
  std::shared_ptr<const sim::World> world_;          // robot
  std::unique_ptr<const RobotSystemConfig> robot_;  // robot
};

// A system of the spec: SystemFactory(spec, origin).Make(), for one system alone.
std::unique_ptr<System> MakeSystem(const SystemSpec& spec, const std::string& origin);
// Checks a spec as SystemFactory reads it, without building the world (sim::InputError naming
// `origin` and the field).
void ValidateSystemSpec(const SystemSpec& spec, const std::string& origin);

// The robot half of the factory (search/robot_spec.cpp): the configuration a robot spec
// describes, checked.
RobotSystemConfig RobotConfigFromSpec(const SystemSpec& spec, const std::string& origin);

}  // namespace mldm::search
