/// @file
/// The planner kinds: each defined once, here, with its name, its parameters and the factory of
/// its selector (planner/goal_selector.h). Everything that lists planner kinds reads this
/// registry: planner.kind's choices, the configuration and case readers, the command line's
/// --planner choices and help, evaluate's default planners and the conformance test.
///
/// Adding a planner takes one new file in planner/kinds/ (its selector and a function that
/// returns its PlannerKind, DefinePlannerKind below) and one line in planner/registry.cpp's
/// list; docs/DESIGN.md has a worked example.
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "planner/goal_selector.h"
#include "sim/config.h"

namespace mldm::planner {

struct PlannerConfig;

struct PlannerKind {
  std::string name;     ///< planner.kind's value and --planner's choice: "mldm"
  std::string summary;  ///< one line, for help texts
  /// The kind's own parameters (`planner.<name>.*`): its struct at the defaults (empty when it has
  /// none), and how to bind them to a registry under a prefix.
  std::any defaults;
  std::function<void(sim::ConfigRegistry&, std::any& params, const std::string& prefix)> register_params;
  /// A new selector for an episode: the kind's parameters come from config.kinds; `seed` is the
  /// episode's, for a selector with a random stream of its own.
  std::function<std::unique_ptr<GoalSelector>(const PlannerConfig& config, std::uint64_t seed)> make;
};

/// Every kind, in the order of planner/registry.cpp's list (the order of help texts and tables).
const std::vector<PlannerKind>& PlannerKinds();
/// The kind of that name, or null.
const PlannerKind* FindPlannerKind(std::string_view name);
std::vector<std::string> PlannerKindNames();
/// "mldm, hcp, nbv or hfe": for messages.
std::string PlannerKindList();
/// "mldm | hcp | nbv | hfe": for help texts.
std::string PlannerKindChoices();

/// A kind whose selector is `Sel`, constructed as Sel(const Params&, std::uint64_t seed), with
/// the parameters `Params` bound by `bind(registry, params, prefix)`. A kind without parameters
/// passes an empty struct and a bind that adds nothing.
template <class Params, class Sel>
PlannerKind DefinePlannerKind(std::string name, std::string summary,
                              void (*bind)(sim::ConfigRegistry&, Params&, const std::string& prefix));

}  // namespace mldm::planner

#include "planner/planner_config.h"

namespace mldm::planner {

template <class Params, class Sel>
PlannerKind DefinePlannerKind(std::string name, std::string summary,
                              void (*bind)(sim::ConfigRegistry&, Params&, const std::string& prefix)) {
  PlannerKind k;
  k.name = name;
  k.summary = std::move(summary);
  k.defaults = Params{};
  k.register_params = [bind](sim::ConfigRegistry& r, std::any& params, const std::string& prefix) {
    bind(r, *std::any_cast<Params>(&params), prefix);
  };
  k.make = [name](const PlannerConfig& config, std::uint64_t seed) -> std::unique_ptr<GoalSelector> {
    return std::make_unique<Sel>(config.kinds.Of<Params>(name), seed);
  };
  return k;
}

}  // namespace mldm::planner
