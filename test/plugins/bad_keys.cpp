// A plugin whose system registers a parameter in the solver's namespace (ast.*): mldm-ast must
// refuse it rather than let --set ast.top_k reach the wrong field.
#include <memory>

#include "ast/plugin.h"
#include "ast/walk1d.h"

namespace {
class Builder final : public mldm::ast::SystemBuilder {
 public:
  void RegisterParams(mldm::sim::ConfigRegistry& r) override { r.Add("ast.top_k", &top_k_, 1, 100, "a key that is not the plugin's to take"); }
  std::unique_ptr<mldm::ast::Simulation> Make() const override { return std::make_unique<mldm::ast::Walk1d>(); }

 private:
  int top_k_ = 3;
};
void Register(mldm::ast::PluginRegistrar& r) {
  r.Add({"bad_keys", "a walk with a parameter in ast.*", [] { return std::make_unique<Builder>(); }, ""});
}
}  // namespace

MLDM_AST_PLUGIN(Register)
