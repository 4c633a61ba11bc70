// HFE, hierarchical frontier exploration (after Umari and Mukhopadhyay): no local policy; the
// frontier of most gain per metre of graph path, kept until within planner.hfe.reach_m, over
// the frontiers of the known map (planner.hfe.frontiers = "map", the classic method) or of the
// covered area.
#include "planner/planning_cycle.h"
#include "planner/registry.h"

namespace mldm::planner {

namespace {

struct HfeParams {
  double reach_m = 2.0;
  std::string frontiers = "map";  // "map" (Umari and Mukhopadhyay's frontiers) or "coverage"
};

void RegisterHfe(sim::ConfigRegistry& r, HfeParams& p, const std::string& k) {
  r.Add(k + "frontiers", &p.frontiers, {"map", "coverage"}, "HFE's frontiers: of the known map (classic) or of the covered area");
  r.Add(k + "reach_m", &p.reach_m, 0.1, 50, "HFE frontier reached within this");
}

class Hfe final : public Selector<Hfe> {
 public:
  Hfe(const HfeParams& params, std::uint64_t /*seed*/) : p_(params) {}

  void Select(PlanningCycle& cycle, Decision& d) override {
    // Greedy: gain per metre, near frontiers included.
    const GlobalQuery query{.gain_per_metre = true, .near_frontiers = true};
    if (committed_.Pursue(cycle, p_.reach_m, query, d)) return;
    d.global = cycle.EvaluateGlobal(query);
    if (d.global.found) {
      d.chosen = PolicyKind::kGlobal;
      d.reason = "frontier";
      committed_.Commit(d.global);
    }
  }
  std::string FrontierSource(const FrontierParams&) const override { return p_.frontiers; }
  void OnWholeMapPlan(const PolicyEval& global) override { committed_.Commit(global); }

 private:
  HfeParams p_;
  CommittedFrontier committed_;
};

}  // namespace

PlannerKind HfePlannerKind() {
  return DefinePlannerKind<HfeParams, Hfe>("hfe", "HFE: the frontier of most gain per metre, kept until reached", RegisterHfe);
}

}  // namespace mldm::planner
