/// @file
/// User systems for the command line: a shared library (a plugin) that registers systems
/// through a small, versioned C entry point, so that `mldm-ast stress|search|estimate|compare|
/// replay|regress --plugin libmysys.so --system NAME` runs them like walk1d and the robot
/// (docs/AST.md, "Plugins"). A plugin links mldm::ast alone:
///
/// @code
/// #include "ast/plugin.h"
///
/// class MyBuilder final : public mldm::ast::SystemBuilder {
///  public:
///   void RegisterParams(mldm::sim::ConfigRegistry& r) override { r.Add("radius", &radius_, 0.1, 1e6, "..."); }
///   std::unique_ptr<mldm::ast::Simulation> Make() const override { return std::make_unique<MySim>(radius_); }
///  private:
///   double radius_ = 9.0;
/// };
///
/// void Register(mldm::ast::PluginRegistrar& r) {
///   r.Add({"mysys", "my system", [] { return std::make_unique<MyBuilder>(); }, "mcts"});
/// }
/// MLDM_AST_PLUGIN(Register)
/// @endcode
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "ast/simulation.h"
#include "sim/config.h"

/// The version of this interface: of the two entry points, of SystemBuilder, SystemKind and
/// PluginRegistrar, and of the classes they hand over (ast::Simulation, sim::ConfigRegistry).
/// A plugin reports the version it was built with, and mldm-ast loads only its own. It changes
/// whenever any of those classes changes in a way that a plugin built earlier would misread.
#define MLDM_AST_PLUGIN_ABI_VERSION 1

namespace mldm::ast {

/// One kind of system of a plugin, with its parameters: a builder holds one set of parameter
/// values and makes simulations of them.
class SystemBuilder {
 public:
  virtual ~SystemBuilder() = default;
  /// Binds the system's parameters to this builder's fields (sim::ConfigRegistry::Add: a key,
  /// the field with its default, its range and a description). They are the keys of
  /// `--set key=value` and of a configuration file, and what a case file keeps of the system.
  virtual void RegisterParams(sim::ConfigRegistry& registry) = 0;
  /// Checks the parameters together, once they are loaded (what the registry's ranges cannot
  /// say); a bad combination throws sim::InputError(origin, key, value, why). The default
  /// accepts every combination.
  virtual void Check(const std::string& origin) const { (void)origin; }
  /// A fresh simulation of these parameters, as the solvers and estimators need it (the
  /// contract of ast::Simulation). Called from several threads at once: it must not change
  /// the builder.
  virtual std::unique_ptr<Simulation> Make() const = 0;
};

/// A system a plugin offers.
struct SystemKind {
  /// What `--system` names it by: 1 to 64 letters, digits, '_', '-' or '.', and not one of the
  /// built-in systems ("walk1d", "robot") or of a plugin loaded before.
  std::string name;
  /// One line for the user: what the system is.
  std::string description;
  /// A builder with the default parameters; called once for every system spec read.
  std::function<std::unique_ptr<SystemBuilder>()> builder;
  /// The solver `mldm-ast stress` runs when no --solver is given: "mcts", "random" or "cem";
  /// empty, MCTS. docs/AST.md ("Which solver when") says which wins on which kind of system:
  /// the cross-entropy method where the likeliest failure is a steady push, MCTS where it needs
  /// a coordinated sequence.
  std::string solver;
};

/// What a plugin's registration function is given: it adds each of its systems once.
class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  /// Adds a system; a bad or taken name is reported when the registration returns.
  virtual void Add(SystemKind kind) = 0;
};

}  // namespace mldm::ast

extern "C" {
/// Entry point 1: the MLDM_AST_PLUGIN_ABI_VERSION the plugin was built with. mldm-ast calls it
/// first, and nothing else of a plugin of another version.
int mldm_ast_plugin_abi_version(void);
/// Entry point 2: registers the plugin's systems with `registrar` (not null). Called once.
void mldm_ast_plugin_register(mldm::ast::PluginRegistrar* registrar);
}

/// Defines both entry points of a plugin around `register_function`, a function (or lambda)
/// taking a mldm::ast::PluginRegistrar&. Use it once, in one source file of the plugin.
#define MLDM_AST_PLUGIN(register_function)                                                     \
  extern "C" __attribute__((visibility("default"))) int mldm_ast_plugin_abi_version(void) {    \
    return MLDM_AST_PLUGIN_ABI_VERSION;                                                        \
  }                                                                                            \
  extern "C" __attribute__((visibility("default"))) void mldm_ast_plugin_register(             \
      ::mldm::ast::PluginRegistrar* registrar) {                                               \
    register_function(*registrar);                                                             \
  }
