// MLDM, the paper's planner: every cycle it evaluates both the local and the global coverage
// policy and chooses between them by Algorithm 1 (planner/mldm.h): the argmax of P_hat U, where
// P_hat = h / (J D) (Eq. 8) weighs each policy's recent history of being found (h), the CVaR
// risk along its path (J) and the discrepancy between x_A* and x_kino (D, Eq. 9), with the
// J_max and D_max overrides.
#include <deque>
#include <utility>

#include "planner/mldm.h"
#include "planner/planning_cycle.h"
#include "planner/registry.h"

namespace mldm::planner {

namespace {

void RegisterMldm(sim::ConfigRegistry& r, MldmParams& p, const std::string& k) {
  r.Add(k + "history_window_s", &p.history_window_s, 0.1, 600, "h: window of the policy history");
  r.Add(k + "j_max", &p.j_max, 0, 1e6, "Algorithm 1: J_max");
  r.Add(k + "d_max", &p.d_max, 0, 1e6, "Algorithm 1: D_max");
  r.Add(k + "j_floor", &p.j_floor, 1e-6, 100, "J below this counts as this");
  r.Add(k + "d_floor", &p.d_floor, 1e-6, 100, "D below this counts as this");
  r.Add(k + "keep_global", &p.keep_global, 0, 1, "1: the global candidate stays the frontier being followed (until reached, gone or unreachable)");
  r.Add(k + "keep_reach_m", &p.keep_reach_m, 0.1, 50, "keep_global: the frontier is reached this near");
  r.Add(k + "switch_margin", &p.switch_margin, 0, 100, "the policy being followed keeps the argmax unless the other's P_hat U is this much larger (share)");
}

class Mldm final : public Selector<Mldm> {
 public:
  Mldm(const MldmParams& params, std::uint64_t /*seed*/) : p_(params) {}

  void Select(PlanningCycle& cycle, Decision& d) override {
    const double now = cycle.now();
    d.local = cycle.EvaluateLocal();
    d.global = KeptGlobal(cycle);
    Remember(local_history_, now, d.local.found);
    Remember(global_history_, now, d.global.found);
    Score(d.local, local_history_, now);
    Score(d.global, global_history_, now);
    const Choice incumbent = cycle.active() == PolicyKind::kLocal    ? Choice::kLocal
                             : cycle.active() == PolicyKind::kGlobal ? Choice::kGlobal
                                                                      : Choice::kNone;
    const Decided decided = Decide(Terms(d.local), d.local.p_hat, Terms(d.global), d.global.p_hat, p_, incumbent);
    d.chosen = decided.choice == Choice::kLocal    ? PolicyKind::kLocal
               : decided.choice == Choice::kGlobal ? PolicyKind::kGlobal
                                                   : PolicyKind::kNone;
    d.reason = decided.reason;
    if (d.chosen == PolicyKind::kGlobal) kept_.Commit(d.global);
    else kept_.frontier = -1;
  }
  void OnWholeMapPlan(const PolicyEval& global) override { kept_.Commit(global); }

 private:
  using History = std::deque<std::pair<double, bool>>;  // (cycle time, whether the policy was found)

  // The global candidate: with keep_global, the frontier being followed while it is alive,
  // farther than keep_reach_m and reachable; otherwise the best frontier of this cycle.
  PolicyEval KeptGlobal(PlanningCycle& cycle) {
    PolicyEval kept;
    if (p_.keep_global && cycle.active() == PolicyKind::kGlobal && kept_.Keep(cycle, p_.keep_reach_m, {}, kept)) return kept;
    kept_.frontier = -1;
    return cycle.EvaluateGlobal();
  }

  static PolicyTerms Terms(const PolicyEval& e) { return {e.found, e.utility, e.risk, e.discrepancy}; }

  void Remember(History& h, double now, bool found) const {
    h.emplace_back(now, found);
    while (!h.empty() && now - h.front().first > p_.history_window_s) h.pop_front();
  }

  void Score(PolicyEval& e, const History& history, double now) const {
    const int h = PolicyHistory(history, now, p_.history_window_s);
    e.history = h;
    e.p_hat = PHat(Terms(e), h, p_);
  }

  MldmParams p_;
  History local_history_, global_history_;
  CommittedFrontier kept_;
};

}  // namespace

PlannerKind MldmPlannerKind() {
  return DefinePlannerKind<MldmParams, Mldm>("mldm", "MLDM: local or global policy by Algorithm 1 (risk-aware)", RegisterMldm);
}

}  // namespace mldm::planner
