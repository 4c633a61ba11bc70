#include "planner/mldm.h"

#include <algorithm>

namespace mldm::planner {

int PolicyHistory(const std::deque<std::pair<double, bool>>& history, double now, double window_s) {
  int h = 0;
  for (const auto& [t, found] : history) h += (found && t <= now && now - t <= window_s) ? 1 : 0;
  return h;
}

double PHat(const PolicyTerms& t, int h, const MldmParams& p) {
  if (!t.found) return 0.0;
  return h / (std::max(t.risk, p.j_floor) * std::max(t.discrepancy, p.d_floor));
}

Decided Decide(const PolicyTerms& local, double p_local, const PolicyTerms& global, double p_global, const MldmParams& p,
               Choice incumbent) {
  if (local.found && global.found) {
    const double keep = 1.0 + p.switch_margin;
    const double score_local = p_local * local.utility * (incumbent == Choice::kLocal ? keep : 1.0);
    const double score_global = p_global * global.utility * (incumbent == Choice::kGlobal ? keep : 1.0);
    Decided d{score_local >= score_global ? Choice::kLocal : Choice::kGlobal, "argmax"};
    const PolicyTerms& c = d.choice == Choice::kLocal ? local : global;
    if (c.risk > p.j_max || c.discrepancy > p.d_max) {
      d.reason = c.risk > p.j_max ? "j_max" : "d_max";
      d.choice = d.choice == Choice::kLocal ? Choice::kGlobal : Choice::kLocal;
    }
    return d;
  }
  // Only one policy exists; the override has no other policy to switch to.
  if (local.found) return {Choice::kLocal, "only"};
  if (global.found) return {Choice::kGlobal, "only"};
  return {Choice::kNone, "none"};
}

}  // namespace mldm::planner
