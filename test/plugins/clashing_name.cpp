// A plugin that registers a system under a built-in system's name.
#include <memory>

#include "ast/plugin.h"
#include "ast/walk1d.h"

namespace {
class Builder final : public mldm::ast::SystemBuilder {
 public:
  void RegisterParams(mldm::sim::ConfigRegistry&) override {}
  std::unique_ptr<mldm::ast::Simulation> Make() const override { return std::make_unique<mldm::ast::Walk1d>(); }
};
void Register(mldm::ast::PluginRegistrar& r) {
  r.Add({"walk1d", "walk1d again", [] { return std::make_unique<Builder>(); }, ""});
}
}  // namespace

MLDM_AST_PLUGIN(Register)
