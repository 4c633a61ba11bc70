// A plugin of the right version whose registration adds no system.
#include "ast/plugin.h"

namespace {
void Register(mldm::ast::PluginRegistrar&) {}
}  // namespace

MLDM_AST_PLUGIN(Register)
