// A plugin built for another version of the plugin interface: mldm-ast must refuse it without
// calling its registration.
#include <cstdio>
#include <cstdlib>

#include "ast/plugin.h"

extern "C" __attribute__((visibility("default"))) int mldm_ast_plugin_abi_version(void) { return MLDM_AST_PLUGIN_ABI_VERSION + 41; }
extern "C" __attribute__((visibility("default"))) void mldm_ast_plugin_register(mldm::ast::PluginRegistrar*) {
  std::fprintf(stderr, "registration of a plugin of the wrong version was called\n");
  std::abort();
}
