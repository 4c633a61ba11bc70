/// @file
/// Loading user systems from plugins (ast/plugin.h) and running them as search::Systems, so that
/// every command that takes --system (stress, stress-compare, search, estimate, compare) and
/// every one that reads a case (replay, regress) takes a plugin's systems as it takes walk1d.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ast/plugin.h"
#include "search/system.h"

namespace mldm::search {

/// Loads the plugin at `path` (dlopen) and registers its systems for this process: after a
/// check that it exports both entry points and was built with this MLDM_AST_PLUGIN_ABI_VERSION,
/// and that it registers at least one system, each with a free name. Anything wrong is a
/// sim::InputError naming "--plugin" and the path. Loading the same file twice is a no-op.
/// Call it before any thread uses the systems (the command line does so right after parsing);
/// a plugin stays loaded until the process ends.
void LoadPlugin(const std::string& path);

/// Registers `builder`'s parameters (those of the plugin system `system`) into `registry`, and
/// refuses, as a sim::InputError naming --plugin and the library, keys that are empty, taken
/// twice, or in a namespace of mldm-ast's own ("ast.*", the solver's; "format").
void RegisterPluginParams(ast::SystemBuilder& builder, const std::string& system, sim::ConfigRegistry& registry);

/// A loaded plugin's system, or null. The pointer stays valid while the process runs.
const ast::SystemKind* FindPluginSystem(const std::string& name);
/// The names of the plugin systems loaded, in the order they were registered.
std::vector<std::string> PluginSystemNames();
/// The library a plugin system came from (as given to LoadPlugin), or "" if none has that name.
std::string PluginOfSystem(const std::string& name);

/// One set of parameters of a plugin system, read and checked: `configuration` is the JSON of
/// its parameters (keys left out keep their defaults; unknown keys and bad values are
/// sim::InputErrors naming `origin`).
class PluginSystemFactory {
 public:
  PluginSystemFactory(const std::string& name, const nlohmann::json& configuration, const std::string& origin);
  /// A fresh system; safe from several threads at once.
  std::unique_ptr<System> Make() const;
  /// Every parameter with its value, as a SystemSpec keeps it.
  nlohmann::json ConfigurationJson() const;

 private:
  std::string name_;
  std::vector<std::string> event_kinds_;
  std::shared_ptr<ast::SystemBuilder> builder_;
};

}  // namespace mldm::search
