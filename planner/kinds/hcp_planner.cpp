// HCP, the hierarchical coverage planner without MLDM (the paper's baseline, after Kim et al.):
// the local policy whenever it has one; otherwise the global policy's best frontier, kept as
// the target until the robot is within planner.hcp.reach_m of it.
#include "planner/planning_cycle.h"
#include "planner/registry.h"

namespace mldm::planner {

namespace {

struct HcpParams {
  double reach_m = 3.0;  // a chosen global frontier is kept until the robot is this near
};

void RegisterHcp(sim::ConfigRegistry& r, HcpParams& p, const std::string& k) {
  r.Add(k + "reach_m", &p.reach_m, 0.1, 50, "HCP keeps a global frontier until this near");
}

class Hcp final : public Selector<Hcp> {
 public:
  Hcp(const HcpParams& params, std::uint64_t /*seed*/) : p_(params) {}

  void Select(PlanningCycle& cycle, Decision& d) override {
    if (committed_.Pursue(cycle, p_.reach_m, {}, d)) return;
    d.local = cycle.EvaluateLocal();
    if (d.local.found) {
      d.chosen = PolicyKind::kLocal;
      d.reason = "local_preferred";
      return;
    }
    d.global = cycle.EvaluateGlobal();
    if (d.global.found) {
      d.chosen = PolicyKind::kGlobal;
      d.reason = "no_local";
      committed_.Commit(d.global);
    }
  }
  void OnWholeMapPlan(const PolicyEval& global) override { committed_.Commit(global); }

 private:
  HcpParams p_;
  CommittedFrontier committed_;
};

}  // namespace

PlannerKind HcpPlannerKind() {
  return DefinePlannerKind<HcpParams, Hcp>("hcp", "HCP: the local policy while it has one, else a committed global frontier",
                                           RegisterHcp);
}

}  // namespace mldm::planner
