#include "planner/planner_config.h"

#include <algorithm>
#include <numbers>

#include "planner/registry.h"

namespace mldm::planner {

KindParameters::KindParameters() {
  for (const PlannerKind& k : PlannerKinds()) by_kind_.emplace(k.name, k.defaults);
}

std::any& KindParameters::Find(std::string_view kind) {
  const auto it = by_kind_.find(kind);
  if (it == by_kind_.end()) throw std::logic_error("no planner kind " + std::string(kind));
  return it->second;
}

const std::any& KindParameters::Find(std::string_view kind) const {
  const auto it = by_kind_.find(kind);
  if (it == by_kind_.end()) throw std::logic_error("no planner kind " + std::string(kind));
  return it->second;
}

double ClearanceReadUpTo(const PlannerConfig& config, double resolution_m) {
  return std::max({config.cost.hard_clearance_m, config.cost.soft_clearance_m,
                   config.kino.safe_clearance_m + resolution_m * std::numbers::sqrt2});
}

void RegisterPlannerConfig(sim::ConfigRegistry& r, PlannerConfig& c) {
  const std::string k = "planner.";
  r.Add(k + "kind", &c.kind, PlannerKindNames(), "which planner: MLDM or a baseline");
  r.Add(k + "map.resolution_m", &c.map.resolution_m, 0.1, 2, "robot map cell");
  r.Add(k + "map.clear_core", &c.map.clear_core, 0, 1, "occupied cells are cleared only by beams this near their centre (cells)");
  r.Add(k + "map.latch_range_m", &c.map.latch_range_m, 0, 20, "returns this close latch their cell occupied for good");
  r.Add(k + "map.max_trace_m", &c.map.max_trace_m, 1, 100, "free space traced along beams up to this range");
  r.Add(k + "kino.ftol_rel", &c.kino.ftol_rel, 1e-9, 1, "relative decrease of the cost at which a solve stops");
  r.Add(k + "cost.hard_clearance_m", &c.cost.hard_clearance_m, 0, 5, "A*: blocked closer than this to an occupied cell");
  r.Add(k + "cost.soft_clearance_m", &c.cost.soft_clearance_m, 0, 10, "A*: penalized closer than this");
  r.Add(k + "cost.clearance_weight", &c.cost.clearance_weight, 0, 100, "A*: penalty at the hard clearance");
  r.Add(k + "cost.risk_weight", &c.cost.risk_weight, 0, 100, "A*: cost multiplier per unit of CVaR risk");
  r.Add(k + "cost.max_risk", &c.cost.max_risk, 0, 1, "A*: riskier cells are blocked");
  r.Add(k + "cost.unobserved_risk", &c.cost.unobserved_risk, 0, 1, "risk assumed where the terrain is unobserved");
  r.Add(k + "frontier.min_cells", &c.frontier.min_cells, 1, 1000, "smallest frontier cluster");
  r.Add(k + "frontier.max_extent_m", &c.frontier.max_extent_m, 0.5, 100, "frontier clusters are split beyond this");
  r.Add(k + "frontier.gain_radius_m", &c.frontier.gain_radius_m, 0.5, 50, "frontier gain: unknown area within this radius");
  r.Add(k + "local_irm.size_m", &c.local_irm.size_m, 4, 32, "local IRM side (at most 32 cells)");
  r.Add(k + "local_irm.cell_m", &c.local_irm.cell_m, 0.5, 4, "local IRM cell");
  r.Add(k + "local.horizon", &c.local.horizon, 1, 40, "T^l: local policy horizon in cells (Eq. 1)");
  r.Add(k + "local.discount", &c.local.discount, 0.01, 1, "gamma_l (Eq. 1)");
  r.Add(k + "local.beam_width", &c.local.beam_width, 1, 512, "beam search width");
  r.Add(k + "local.view_radius_m", &c.local.view_radius_m, 0.5, 10, "reward radius around each path node");
  r.Add(k + "local.min_reward_m2", &c.local.min_reward_m2, 0, 1000, "no local policy below this utility");
  r.Add(k + "local.goal_share", &c.local.goal_share, 0.1, 1, "the local goal: where this share of the reward is collected");
  r.Add(k + "local.min_goal_distance_m", &c.local.min_goal_distance_m, 0, 20, "the local goal is at least this far");
  r.Add(k + "global_irm.breadcrumb_spacing_m", &c.global_irm.breadcrumb_spacing_m, 0.5, 50, "breadcrumb spacing");
  r.Add(k + "global_irm.breadcrumb_link_m", &c.global_irm.breadcrumb_link_m, 1, 100, "breadcrumb link range");
  r.Add(k + "global_irm.frontier_link_m", &c.global_irm.frontier_link_m, 1, 100, "frontier-to-breadcrumb link range");
  r.Add(k + "global_irm.frontier_match_m", &c.global_irm.frontier_match_m, 0.1, 20, "frontier identity across cycles");
  r.Add(k + "global_irm.line_clearance_m", &c.global_irm.line_clearance_m, 0, 5, "edges keep this clearance");
  r.Add(k + "global_irm.reach_tolerance_m", &c.global_irm.reach_tolerance_m, 0, 10, "a node the footprint cannot reach counts as reached this near");
  r.Add(k + "global_irm.min_gain_m2", &c.global_irm.min_gain_m2, 0, 1000, "frontiers of less gain are dropped");
  r.Add(k + "global.discount", &c.global.discount, 0.01, 1, "gamma_g per step (Eq. 2)");
  r.Add(k + "global.step_m", &c.global.step_m, 0.1, 100, "path length of one global step");
  r.Add(k + "global.risk_weight", &c.global.risk_weight, 0, 100, "graph search: length + weight * risk");
  r.Add(k + "global.min_distance_m", &c.global.min_distance_m, 0, 100, "nearer frontiers are left to the local policy");
  r.Add(k + "kino.steps", &c.kino.steps, 2, 40, "N: kinodynamic horizon steps");
  r.Add(k + "kino.dt_s", &c.kino.dt_s, 0.05, 2, "kinodynamic step");
  r.Add(k + "kino.ref_speed_mps", &c.kino.ref_speed_mps, 0.05, 5, "reference speed along x_A*");
  r.Add(k + "kino.w_track", &c.kino.w_track, 0, 1000, "tracking weight");
  r.Add(k + "kino.w_smooth_v", &c.kino.w_smooth_v, 0, 1000, "speed-change weight");
  r.Add(k + "kino.w_smooth_w", &c.kino.w_smooth_w, 0, 1000, "turn-rate-change weight");
  r.Add(k + "kino.w_clearance", &c.kino.w_clearance, 0, 10000, "clearance penalty weight");
  r.Add(k + "kino.safe_clearance_m", &c.kino.safe_clearance_m, 0, 5, "clearance the trajectory keeps");
  r.Add(k + "kino.algorithm", &c.kino.algorithm, {"lbfgs", "slsqp", "ccsaq", "gauss_newton"}, "solver: an NLopt algorithm or our Gauss-Newton");
  r.Add(k + "kino.max_evaluations", &c.kino.max_evaluations, 1, 10000, "objective evaluation budget per solve");
  // Each kind's own, in the registry's order.
  for (const PlannerKind& kind : PlannerKinds())
    if (kind.register_params) kind.register_params(r, c.kinds.Find(kind.name), k + kind.name + ".");
  r.Add(k + "exec.cycle_s", &c.exec.cycle_s, 0.05, 60, "planning period");
  r.Add(k + "exec.min_cycle_s", &c.exec.min_cycle_s, 0, 60, "shortest time between cycles, even when replanning early");
  r.Add(k + "exec.keep_margin", &c.exec.keep_margin, 0, 10, "a new plan must beat the current one by this share");
  r.Add(k + "exec.window_m", &c.exec.window_m, 8, 200, "cost-grid window around the robot");
  r.Add(k + "exec.goal_reach_m", &c.exec.goal_reach_m, 0.1, 10, "end of x_A* reached within this");
  r.Add(k + "exec.safety_margin_m", &c.exec.safety_margin_m, 0, 2, "safety layer: clearance kept from scan points");
  r.Add(k + "exec.safety_horizon_s", &c.exec.safety_horizon_s, 0, 5, "safety layer: predicted motion checked");
  r.Add(k + "exec.stall_time_s", &c.exec.stall_time_s, 0.1, 30, "commanded but not moving this long: back off");
  r.Add(k + "exec.backoff_speed_mps", &c.exec.backoff_speed_mps, 0, 2, "backing-off speed");
  r.Add(k + "exec.backoff_time_s", &c.exec.backoff_time_s, 0, 10, "backing-off duration");
  r.Add(k + "exec.blocked_time_s", &c.exec.blocked_time_s, 0.1, 60, "safety layer overriding this long: the plan failed");
  r.Add(k + "exec.blacklist_s", &c.exec.blacklist_s, 0, 600, "a failed goal is avoided this long");
  r.Add(k + "exec.blacklist_radius_m", &c.exec.blacklist_radius_m, 0, 20, "radius around a failed goal");
  r.Add(k + "exec.blacklist_doublings", &c.exec.blacklist_doublings, 0, 20, "a goal that fails again is avoided twice as long, up to 2^this times");
  r.Add(k + "exec.progress_timeout_s", &c.exec.progress_timeout_s, 1, 600, "a global target not approached within this is blacklisted");
  r.Add(k + "exec.progress_m", &c.exec.progress_m, 0, 50, "approach that counts as progress");
  r.Add(k + "exec.idle_timeout_s", &c.exec.idle_timeout_s, 1, 600, "the local policy covering nothing this long: the area around its goal is written off");
  r.Add(k + "exec.target_budget_s", &c.exec.target_budget_s, 1, 3600, "a frontier targeted this long in all without being reached is given up for 3 blacklist periods");
  r.Add(k + "exec.kino_period_s", &c.exec.kino_period_s, 0, 10, "x_kino is solved again this often while tracking");
  r.Add(k + "exec.stuck_time_s", &c.exec.stuck_time_s, 1, 600, "within stuck_radius_m this long with a plan: the way ahead is marked impassable");
  r.Add(k + "exec.stuck_radius_m", &c.exec.stuck_radius_m, 0.1, 50, "see stuck_time_s");
  r.Add(k + "exec.nogo_radius_m", &c.exec.nogo_radius_m, 0.1, 5, "radius of a place marked impassable");
  r.Add(k + "exec.recovery_turn_rps", &c.exec.recovery_turn_rps, 0, 5, "turn rate when no policy exists");
}

}  // namespace mldm::planner
