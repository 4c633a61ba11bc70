#include "planner/planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/world.h"

namespace mldm::planner {

const char* PolicyName(PolicyKind k) {
  switch (k) {
    case PolicyKind::kLocal: return "local";
    case PolicyKind::kGlobal: return "global";
    case PolicyKind::kNone: return "none";
  }
  return "none";
}

void RegisterPlannerConfig(sim::ConfigRegistry& r, PlannerConfig& c) {
  const std::string k = "planner.";
  r.Add(k + "kind", &c.kind, {"mldm", "hcp", "nbv", "hfe"}, "which planner: MLDM or a baseline");
  r.Add(k + "map.resolution_m", &c.map.resolution_m, 0.1, 2, "robot map cell");
  r.Add(k + "map.clear_core", &c.map.clear_core, 0, 1, "occupied cells are cleared only by beams this near their centre (cells)");
  r.Add(k + "map.latch_range_m", &c.map.latch_range_m, 0, 20, "returns this close latch their cell occupied for good");
  r.Add(k + "map.max_trace_m", &c.map.max_trace_m, 1, 100, "free space traced along beams up to this range");
  r.Add(k + "kino.ftol_rel", &c.kino.ftol_rel, 1e-9, 1, "NLopt relative tolerance on the cost");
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
  r.Add(k + "kino.algorithm", &c.kino.algorithm, {"lbfgs", "slsqp", "ccsaq"}, "NLopt algorithm");
  r.Add(k + "kino.max_evaluations", &c.kino.max_evaluations, 1, 10000, "NLopt evaluation budget");
  r.Add(k + "mldm.history_window_s", &c.mldm.history_window_s, 0.1, 600, "h: window of the policy history");
  r.Add(k + "mldm.j_max", &c.mldm.j_max, 0, 1e6, "Algorithm 1: J_max");
  r.Add(k + "mldm.d_max", &c.mldm.d_max, 0, 1e6, "Algorithm 1: D_max");
  r.Add(k + "mldm.j_floor", &c.mldm.j_floor, 1e-6, 100, "J below this counts as this");
  r.Add(k + "mldm.d_floor", &c.mldm.d_floor, 1e-6, 100, "D below this counts as this");
  r.Add(k + "hcp.reach_m", &c.hcp.reach_m, 0.1, 50, "HCP keeps a global frontier until this near");
  r.Add(k + "nbv.samples", &c.nbv.samples, 1, 1000, "NBV viewpoint samples");
  r.Add(k + "nbv.radius_m", &c.nbv.radius_m, 1, 50, "NBV sampling radius");
  r.Add(k + "nbv.cost_lambda", &c.nbv.cost_lambda, 0, 10, "NBV score = gain * exp(-lambda * distance)");
  r.Add(k + "nbv.reach_m", &c.nbv.reach_m, 0.1, 20, "NBV viewpoint reached within this");
  r.Add(k + "nbv.min_gain_m2", &c.nbv.min_gain_m2, 0, 1000, "below this NBV picks a random viewpoint");
  r.Add(k + "hfe.frontiers", &c.hfe.frontiers, {"map", "coverage"}, "HFE's frontiers: of the known map (classic) or of the covered area");
  r.Add(k + "nbv.gain", &c.nbv.gain, {"map", "coverage"}, "NBV's view gain: unmapped area (classic) or uncovered area");
  r.Add(k + "hfe.reach_m", &c.hfe.reach_m, 0.1, 50, "HFE frontier reached within this");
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

Planner::Planner(const PlannerConfig& config, const sim::World& world, std::uint64_t seed)
    : config_(config),
      robot_(world.params().robot),
      lidar_range_m_(world.params().lidar.range_m),
      terrain_sensor_(world.params().terrain_sensor),
      map_(world.scenario().bounds_min - sim::Vec2{2, 2}, world.scenario().bounds_max + sim::Vec2{2, 2}, config.map),
      rng_(seed, "planner") {}

sim::VelocityCommand Planner::Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) {
  if (scanned) map_.Integrate(state.estimated_pose, state.scan, lidar_range_m_);
  if (!state.alive) return {};
  const double now = state.time_s(world);
  bool planned = false;
  // Cycles come every cycle_s, sooner when a plan ends or is blocked, but never more often than
  // min_cycle_s: a goal that is reached again at once must not make the planner spin.
  if (now >= next_cycle_s_ && now - last_cycle_s_ >= config_.exec.min_cycle_s) {
    Cycle(world, state);
    last_cycle_s_ = now;
    next_cycle_s_ = now + config_.exec.cycle_s;
    planned = true;
  }
  if (scanned || planned) last_command_ = Track(world, state);
  return last_command_;
}

void Planner::Score(PolicyEval& e, const std::deque<std::pair<double, bool>>& history, double now) const {
  const int h = PolicyHistory(history, now, config_.mldm.history_window_s);
  e.history = h;
  e.p_hat = PHat({e.found, e.utility, e.risk, e.discrepancy}, h, config_.mldm);
}

bool Planner::Blacklisted(sim::Vec2 p, double now) const {
  for (const auto& [q, until] : blacklist_)
    if (now < until && sim::Norm(p - q) < config_.exec.blacklist_radius_m) return true;
  return false;
}

bool Planner::PlanTo(const sim::EpisodeState& state, const CostGrid& costs, const std::vector<sim::Vec2>& route,
                     PolicyEval& eval, double risk_beyond) {
  const sim::Pose2 pose = state.estimated_pose;
  // The farthest point of the route inside the cost window that A* can reach, trying at most
  // four from the far end back.
  int attempts = 0;
  for (int i = static_cast<int>(route.size()) - 1; i >= 0 && attempts < 4; --i) {
    const sim::Vec2 goal = route[static_cast<std::size_t>(i)];
    if (costs.BlockedAt(goal) || Blacklisted(goal, now_s_)) continue;
    if (sim::Norm(goal - pose.position()) < config_.exec.goal_reach_m) continue;  // already there: no plan
    ++attempts;
    auto a = Astar(costs, pose.position(), goal);
    if (!a) continue;
    eval.astar_path = std::move(a->path);
    // J: the risk along x_A*, plus (global) the graph's risk beyond its end.
    eval.risk = PathRisk(costs, eval.astar_path) + risk_beyond;
    eval.kino = PlanKinodynamic(config_.kino, robot_, pose, state.odometry.v_mps, state.odometry.omega_rps, eval.astar_path,
                                &costs);
    eval.discrepancy = eval.kino.discrepancy_m;
    return true;
  }
  return false;
}

PolicyEval Planner::EvaluateLocal(const sim::EpisodeState& state, const CostGrid& costs) {
  PolicyEval e;
  const sim::Vec2 r = state.estimated_pose.position();
  const LocalIrm irm(map_, costs, r, config_.local_irm);
  LocalPolicy pol = SolveLocalPolicy(irm, r, config_.local);
  // Keep the current local plan unless the new one is clearly better: replanning from scratch
  // every cycle would make the robot dither between near-equal plans.
  if (active_ == PolicyKind::kLocal && !local_plan_.empty()) {
    std::vector<sim::Vec2> rest{r};
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < local_plan_.size(); ++i)
      if (sim::Norm(local_plan_[i] - r) < sim::Norm(local_plan_[nearest] - r)) nearest = i;
    rest.insert(rest.end(), local_plan_.begin() + static_cast<std::ptrdiff_t>(nearest), local_plan_.end());
    const double kept = PathUtility(irm, rest, config_.local);
    bool clear = true;
    for (const auto& p : rest) clear = clear && !costs.BlockedAt(p);
    if (clear && kept >= config_.local.min_reward_m2 && pol.utility < kept * (1.0 + config_.exec.keep_margin)) {
      pol.path = rest;
      pol.utility = kept;
      pol.found = true;
    }
  }
  e.utility = pol.utility;
  if (!pol.found) return e;
  pol.path.resize(std::min(pol.path.size(), pol.goal_index + 1));  // up to the goal
  e.goal = pol.path.back();
  e.found = PlanTo(state, costs, pol.path, e, 0.0);
  if (e.found) e.route = pol.path;
  return e;
}

PolicyEval Planner::EvaluateGlobal(const sim::EpisodeState& state, const CostGrid& costs, const GridDistances& distances,
                                   const GlobalIrm::Paths& paths, int forced) {
  const sim::Vec2 r = state.estimated_pose.position();
  const bool hfe = config_.kind == "hfe";
  // Candidate frontiers by score, best first (Eq. 2: the reward collected at the frontier after
  // length / step steps; HFE's one-step look-ahead scores gain per metre instead).
  struct Candidate {
    double score, utility;
    int id;
  };
  std::vector<Candidate> candidates;
  for (const GraphNode& n : irm_.nodes()) {
    if (!n.alive || n.kind != NodeKind::kFrontier || !std::isfinite(paths.cost[n.id])) continue;
    if (forced >= 0 && n.id != forced) continue;
    if (forced < 0 && !hfe && sim::Norm(n.p - r) < config_.global.min_distance_m) continue;
    if (Blacklisted(n.p, now_s_)) continue;
    const double length = paths.length[n.id];
    const double utility = n.gain_m2 * std::pow(config_.global.discount, length / config_.global.step_m);
    double score = hfe ? n.gain_m2 / (length + 1.0) : utility;
    if (n.id == global_frontier_) score *= 1.0 + config_.exec.keep_margin;  // hysteresis, as for local plans
    candidates.push_back({score, utility, n.id});
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  PolicyEval e;
  for (std::size_t c = 0; c < candidates.size() && c < 3; ++c) {
    const int f = candidates[c].id;
    std::vector<double> risk_to_go;
    const std::vector<sim::Vec2> route = irm_.PathTo(paths, r, f, &risk_to_go);
    PolicyEval trial;
    trial.frontier = f;
    trial.utility = candidates[c].utility;
    trial.goal = irm_.nodes()[f].p;
    // x_A* goes to the farthest point of the route (the frontier, else a node or a via point of
    // a grid edge on the way) that the grid reaches inside the window, exactly or within the
    // goal tolerance (a frontier may sit too near a wall for the footprint), and that is not
    // already reached; the graph's risk beyond it is added to J.
    if (PlanAlongRoute(state, costs, distances, route, 1, &risk_to_go, 8, trial) >= 0) {
      trial.route.assign(route.begin() + 1, route.end());
      return trial;
    }
    blacklist_.emplace_back(trial.goal, now_s_ + config_.exec.blacklist_s / 2);  // unreachable for now
    if (c == 0) e = trial;  // report the best candidate even if it failed
  }
  return e;
}

int Planner::PlanAlongRoute(const sim::EpisodeState& state, const CostGrid& costs, const GridDistances& distances,
                            const std::vector<sim::Vec2>& route, std::size_t first, const std::vector<double>* risk_to_go,
                            std::size_t max_depth, PolicyEval& eval) {
  const sim::Vec2 r = state.estimated_pose.position();
  for (std::size_t i = route.size(); i-- > first;) {
    const auto q = ReachableNear(costs.grid(), distances, route[i], config_.global_irm.reach_tolerance_m);
    if (!q || sim::Norm(*q - r) < config_.exec.goal_reach_m) continue;
    eval.found = PlanTo(state, costs, {*q}, eval, risk_to_go ? (*risk_to_go)[i] : 0.0);
    if (eval.found) return static_cast<int>(i);
    if (route.size() - i >= max_depth) break;  // no attempts deeper than this from the far end
  }
  return -1;
}

PolicyEval Planner::FallbackGlobal(const sim::EpisodeState& state, const CostGrid& window, const GridDistances& near) {
  PolicyEval e;
  const sim::Vec2 r = state.estimated_pose.position();
  // The route of the last whole-map plan, while its frontier lasts: x_A* to its farthest point
  // the window reaches, as for graph routes; the whole map is searched again only when that fails.
  const auto& nodes = irm_.nodes();
  if (!fallback_route_.empty() && now_s_ < fallback_until_s_ && fallback_frontier_ < static_cast<int>(nodes.size()) &&
      nodes[fallback_frontier_].alive && !Blacklisted(nodes[fallback_frontier_].p, now_s_)) {
    e.frontier = fallback_frontier_;
    e.goal = nodes[fallback_frontier_].p;
    e.utility = fallback_utility_;
    const int i = PlanAlongRoute(state, window, near, fallback_route_, 0, nullptr, fallback_route_.size(), e);
    if (i >= 0) {
      e.route.assign(fallback_route_.begin() + i, fallback_route_.end());
      return e;
    }
    e = PolicyEval{};
  }
  fallback_route_.clear();
  const sim::GridSpec& mg = map_.grid();
  // Optimistic, as exploration planners are: unknown cells may be crossed, at a cost.
  CostParams optimistic = config_.cost;
  optimistic.unknown_passable = true;
  CostGrid costs(map_, state.terrain_belief, terrain_sensor_, optimistic, mg.origin,
                 mg.origin + sim::Vec2{mg.nx * mg.resolution_m, mg.ny * mg.resolution_m});
  costs.Block(nogo_, config_.exec.nogo_radius_m);
  const GridDistances distances = Dijkstra(costs, r);
  const sim::GridSpec& g = costs.grid();
  double best = 0.0;
  sim::Vec2 target;
  for (const GraphNode& n : irm_.nodes()) {
    if (!n.alive || n.kind != NodeKind::kFrontier || Blacklisted(n.p, now_s_)) continue;
    const std::int64_t c = ReachableCellNear(g, distances, n.p, config_.global_irm.reach_tolerance_m);
    if (c < 0) continue;
    const double length = distances.length[static_cast<std::size_t>(c)];
    const double utility = n.gain_m2 * std::pow(config_.global.discount, length / config_.global.step_m);
    if (utility > best) {
      best = utility;
      e.frontier = n.id;
      e.goal = n.p;
      target = g.Center(static_cast<int>(c % g.nx), static_cast<int>(c / g.nx));
    }
  }
  if (e.frontier < 0 || sim::Norm(target - r) < config_.exec.goal_reach_m) return e;
  e.utility = best;
  e.found = PlanTo(state, costs, {target}, e, 0.0);
  if (e.found) {
    fallback_route_ = GridPath(g, distances, target, 2.0);
    fallback_route_.push_back(target);
    e.route = fallback_route_;
    fallback_frontier_ = e.frontier;
    fallback_utility_ = best;
    fallback_until_s_ = now_s_ + 60.0;
  }
  return e;
}

void Planner::Activate(PolicyKind kind, const PolicyEval& eval) {
  if (active_ == PolicyKind::kLocal && kind == PolicyKind::kGlobal) ++switches_l2g_;
  if (active_ == PolicyKind::kGlobal && kind == PolicyKind::kLocal) ++switches_g2l_;
  if (kind != PolicyKind::kNone) active_ = kind;  // the last active policy, for switch counting
  if (kind == PolicyKind::kNone) {
    path_.clear();
    return;
  }
  path_ = eval.astar_path;
  kino_ = eval.kino;
  kino_fresh_ = true;
  goal_ = eval.astar_path.empty() ? eval.goal : eval.astar_path.back();
  local_plan_ = kind == PolicyKind::kLocal ? eval.route : std::vector<sim::Vec2>{};
  global_frontier_ = kind == PolicyKind::kGlobal ? eval.frontier : -1;
}

void Planner::Cycle(const sim::World& world, const sim::EpisodeState& state) {
  ++cycles_;
  const double now = state.time_s(world);
  now_s_ = now;
  std::erase_if(blacklist_, [&](const auto& b) { return b.second <= now; });
  const sim::Vec2 r = state.estimated_pose.position();
  const sim::TerrainSensorParams& sensor = world.params().terrain_sensor;
  const double half = config_.exec.window_m / 2;
  std::erase_if(nogo_, [&](const auto& b) { return b.second <= now; });
  auto grid = std::make_shared<CostGrid>(map_, state.terrain_belief, sensor, config_.cost, r - sim::Vec2{half, half},
                                         r + sim::Vec2{half, half});
  grid->Block(nogo_, config_.exec.nogo_radius_m);
  costs_ = std::move(grid);
  const CostGrid& costs = *costs_;
  FrontierParams frontier_params = config_.frontier;
  if (config_.kind == "hfe") frontier_params.source = config_.hfe.frontiers;
  auto frontiers = frontier_cache_.Extract(map_, frontier_params);
  // Once the map has no frontier left, what remains to do is covering it.
  const auto worth = [&](const Frontier& f) { return f.unknown_m2 >= config_.global_irm.min_gain_m2; };
  if (frontier_params.source != "coverage" && std::none_of(frontiers.begin(), frontiers.end(), worth)) {
    frontier_params.source = "coverage";
    frontiers = frontier_cache_.Extract(map_, frontier_params);
  }
  const GridDistances distances = Dijkstra(costs, r);
  std::vector<GraphUpdate> updates =
      irm_.ComputeUpdates(map_, state.terrain_belief, sensor, r, frontiers, config_.global_irm, &costs, &distances);
  if (graph_disturbance_.Active())
    graph_disturbance_.Perturb(updates, irm_, r, now, config_.global_irm.frontier_match_m, config_.exec.goal_reach_m + 1.0);
  irm_.Apply(updates);

  Decision d;
  d.time_s = now;
  const std::string& kind = config_.kind;
  PolicyKind chosen = PolicyKind::kNone;

  auto prune = [&](std::deque<std::pair<double, bool>>& h) {
    while (!h.empty() && now - h.front().first > config_.mldm.history_window_s) h.pop_front();
  };
  if (kind == "mldm") {
    d.local = EvaluateLocal(state, costs);
    const auto paths = irm_.ShortestPaths(map_, r, config_.global.risk_weight, config_.global_irm, costs, distances);
    d.global = EvaluateGlobal(state, costs, distances, paths, -1);
    local_history_.emplace_back(now, d.local.found);
    global_history_.emplace_back(now, d.global.found);
    prune(local_history_);
    prune(global_history_);
    Score(d.local, local_history_, now);
    Score(d.global, global_history_, now);
    const Decided decided = Decide({d.local.found, d.local.utility, d.local.risk, d.local.discrepancy}, d.local.p_hat,
                                   {d.global.found, d.global.utility, d.global.risk, d.global.discrepancy}, d.global.p_hat,
                                   config_.mldm);
    chosen = decided.choice == Choice::kLocal ? PolicyKind::kLocal : decided.choice == Choice::kGlobal ? PolicyKind::kGlobal : PolicyKind::kNone;
    d.reason = decided.reason;
  } else if (kind == "hcp" || kind == "hfe") {
    const double reach = kind == "hcp" ? config_.hcp.reach_m : config_.hfe.reach_m;
    const auto paths = irm_.ShortestPaths(map_, r, config_.global.risk_weight, config_.global_irm, costs, distances);
    if (committed_frontier_ >= 0) {
      const auto& nodes = irm_.nodes();
      const bool alive = committed_frontier_ < static_cast<int>(nodes.size()) && nodes[committed_frontier_].alive;
      if (alive) committed_goal_ = nodes[committed_frontier_].p;  // frontiers recede as they are approached
      if (alive && sim::Norm(committed_goal_ - r) > reach) {
        d.global = EvaluateGlobal(state, costs, distances, paths, committed_frontier_);
        if (d.global.found) {
          chosen = PolicyKind::kGlobal;
          d.reason = "committed";
        }
      }
      if (chosen == PolicyKind::kNone) committed_frontier_ = -1;
    }
    if (chosen == PolicyKind::kNone && kind == "hcp") {
      d.local = EvaluateLocal(state, costs);
      if (d.local.found) {
        chosen = PolicyKind::kLocal;
        d.reason = "local_preferred";
      }
    }
    if (chosen == PolicyKind::kNone) {
      d.global = EvaluateGlobal(state, costs, distances, paths, -1);
      if (d.global.found) {
        chosen = PolicyKind::kGlobal;
        d.reason = kind == "hcp" ? "no_local" : "frontier";
        committed_frontier_ = d.global.frontier;
        committed_goal_ = d.global.goal;
      }
    }
  } else {  // nbv: sample viewpoints near the robot; best gain discounted by distance
    PolicyEval& e = d.local;
    const bool keep = has_nbv_goal_ && sim::Norm(nbv_goal_ - r) > config_.nbv.reach_m && !costs.BlockedAt(nbv_goal_);
    std::vector<std::pair<double, sim::Vec2>> candidates;
    if (keep) {
      candidates.emplace_back(1.0, nbv_goal_);
      d.reason = "committed";
    } else {
      const double gr = config_.frontier.gain_radius_m;
      std::vector<std::pair<sim::Vec2, double>> views;  // viewpoint, distance
      for (int i = 0; i < config_.nbv.samples; ++i) {
        const double a = rng_.Uniform(-std::numbers::pi, std::numbers::pi);
        const double dist = rng_.Uniform(1.5, config_.nbv.radius_m);
        const sim::Vec2 p = r + sim::Vec2{std::cos(a), std::sin(a)} * dist;
        if (!costs.BlockedAt(p)) views.emplace_back(p, dist);
      }
      double best_gain = 0.0;
      auto score = [&](bool unknown_only) {
        candidates.clear();
        best_gain = 0.0;
        for (const auto& [p, dist] : views) {
          const double gain = ViewGain(map_, p, gr, unknown_only);
          best_gain = std::max(best_gain, gain);
          candidates.emplace_back(gain * std::exp(-config_.nbv.cost_lambda * dist), p);
        }
      };
      score(config_.nbv.gain == "map");
      // Nothing left to map nearby: what remains is covering it.
      if (best_gain < config_.nbv.min_gain_m2 && config_.nbv.gain == "map") score(false);
      // Nothing worth seeing nearby: NBV has no global layer, so it wanders to a random viewpoint.
      if (best_gain < config_.nbv.min_gain_m2)
        for (auto& c : candidates) c.first = rng_.Uniform();
      std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      d.reason = best_gain < config_.nbv.min_gain_m2 ? "random" : "best_view";
    }
    for (std::size_t i = 0; i < candidates.size() && i < 4 && !e.found; ++i) {
      e.goal = candidates[i].second;
      e.utility = candidates[i].first;
      e.found = PlanTo(state, costs, {e.goal}, e, 0.0);
    }
    has_nbv_goal_ = e.found;
    nbv_goal_ = e.goal;
    if (e.found) chosen = PolicyKind::kLocal;
  }
  if (chosen == PolicyKind::kNone && kind != "nbv" && irm_.alive_frontiers() > 0) {
    // Frontiers remain but the graph reaches none inside the window (they were seen from afar
    // and never linked, say): route to the best of them over a cost grid of the whole map.
    d.global = FallbackGlobal(state, costs, distances);
    if (d.global.found) {
      chosen = PolicyKind::kGlobal;
      d.reason = "whole_map";
      if (kind != "mldm") {
        committed_frontier_ = d.global.frontier;
        committed_goal_ = d.global.goal;
      }
    }
  }
  if (chosen == PolicyKind::kNone && kind != "nbv" && irm_.alive_frontiers() > 0 && !blacklist_.empty()) {
    // Every frontier left has failed once: forgive them all and try again, rather than stop.
    blacklist_.clear();
    d.global = FallbackGlobal(state, costs, distances);
    if (d.global.found) {
      chosen = PolicyKind::kGlobal;
      d.reason = "whole_map_retry";
    }
  }
  if (chosen == PolicyKind::kNone) d.reason = "none";
  d.chosen = chosen;
  Activate(chosen, chosen == PolicyKind::kGlobal ? d.global : d.local);
  Watchdog(d, r, now);
  if (recorded_) {
    for (const GraphNode& n : irm_.nodes())
      if (n.alive && n.kind == NodeKind::kFrontier) d.frontiers.emplace_back(n.p, n.gain_m2);
    recorded_->push_back(d);
  }
  last_ = std::move(d);
}

void Planner::Watchdog(const Decision& d, sim::Vec2 r, double now) {
  const ExecParams& x = config_.exec;
  // Stuck in place with a plan (a passage the map shows open but the robot cannot pass): the
  // stretch of x_A* just ahead is marked impassable for a while, and the goal given up.
  if (sim::Norm(r - stuck_ref_) > x.stuck_radius_m || d.chosen == PolicyKind::kNone) {
    stuck_ref_ = r;
    stuck_since_s_ = now;
  } else if (now - stuck_since_s_ >= x.stuck_time_s) {
    double along = 0.0;
    sim::Vec2 ahead = path_.empty() ? goal_ : path_.back();
    for (std::size_t i = 1; i < path_.size(); ++i) {
      along += sim::Norm(path_[i] - path_[i - 1]);
      if (along >= 1.0 + x.nogo_radius_m) {
        ahead = path_[i];
        break;
      }
    }
    if (sim::Norm(ahead - r) > x.nogo_radius_m) nogo_.emplace_back(ahead, now + x.blacklist_s);
    blacklist_.emplace_back(goal_, now + x.blacklist_s);
    if (d.chosen == PolicyKind::kGlobal) blacklist_.emplace_back(d.global.goal, now + x.blacklist_s);
    stuck_ref_ = r;
    stuck_since_s_ = now;
  }
  // The local policy pacing about without covering anything (its reward lies where the robot
  // cannot see from): its goal area is given up for a while.
  if (map_.seen_cells() > idle_cells_ || d.chosen != PolicyKind::kLocal || config_.kind == "nbv") {
    idle_cells_ = map_.seen_cells();
    idle_since_s_ = now;
  } else if (now - idle_since_s_ >= x.idle_timeout_s) {
    // What it was after cannot be covered from where the robot can go (behind a drop-off's
    // risky rim, say): the area around the goal is written off as covered, so that neither
    // policy keeps chasing it.
    const sim::GridSpec& g = map_.grid();
    const double radius = config_.local.view_radius_m;
    const int cr = static_cast<int>(std::ceil(radius / g.resolution_m));
    for (const sim::Vec2 q : {goal_, d.local.goal}) {
      const int cx = g.CellX(q.x), cy = g.CellY(q.y);
      for (int y = cy - cr; y <= cy + cr; ++y)
        for (int xx = cx - cr; xx <= cx + cr; ++xx)
          if (g.Contains(xx, y) && sim::Norm(g.Center(xx, y) - q) <= radius) map_.SetSeen(xx, y);
    }
    blacklist_.emplace_back(goal_, now + x.blacklist_s);
    idle_cells_ = map_.seen_cells();
    idle_since_s_ = now;
  }
  if (d.chosen != PolicyKind::kGlobal) return;
  // A frontier that keeps being chosen and keeps not being reached (the choice alternating
  // between it and others, each resetting the progress watchdog below): after target_budget_s
  // of being the target in all, it is given up for longer.
  {
    const double dt = std::min(now - watch_last_s_, config_.exec.cycle_s);
    watch_last_s_ = now;
    auto it = std::find_if(target_time_.begin(), target_time_.end(), [&](const auto& e) { return e.first == d.global.frontier; });
    if (it == target_time_.end()) {
      target_time_.emplace_back(d.global.frontier, 0.0);
      it = target_time_.end() - 1;
    }
    it->second += dt;
    if (it->second >= x.target_budget_s) {
      blacklist_.emplace_back(d.global.goal, now + 3 * x.blacklist_s);
      target_time_.erase(it);
    }
  }
  double remaining = 0.0;
  sim::Vec2 prev = r;
  for (const sim::Vec2 q : d.global.route) {
    remaining += sim::Norm(q - prev);
    prev = q;
  }
  if (d.global.frontier != watched_frontier_ || remaining < watched_best_m_ - x.progress_m) {
    watched_frontier_ = d.global.frontier;
    watched_best_m_ = remaining;
    watched_since_s_ = now;
  } else if (now - watched_since_s_ >= x.progress_timeout_s) {
    blacklist_.emplace_back(d.global.goal, now + x.blacklist_s);
    watched_frontier_ = -1;
  }
}

void Planner::StartRecording() { recorded_ = std::make_shared<std::vector<Decision>>(); }

namespace {
nlohmann::json Points(const std::vector<sim::Vec2>& pts) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : pts) a.push_back({std::round(p.x * 100) / 100, std::round(p.y * 100) / 100});
  return a;
}
nlohmann::json EvalJson(const PolicyEval& e) {
  nlohmann::json kino = nlohmann::json::array();
  for (const auto& q : e.kino.states) kino.push_back({std::round(q.x * 100) / 100, std::round(q.y * 100) / 100});
  return {{"found", e.found}, {"U", e.utility}, {"J", e.risk}, {"D", e.discrepancy}, {"h", e.history}, {"P", e.p_hat},
          {"goal", {e.goal.x, e.goal.y}}, {"route", Points(e.route)}, {"astar", Points(e.astar_path)}, {"kino", kino}};
}
}  // namespace

std::vector<nlohmann::json> Planner::LogRecords() const {
  std::vector<nlohmann::json> out;
  if (!recorded_) return out;
  for (const Decision& d : *recorded_) {
    const PolicyEval& c = d.chosen == PolicyKind::kGlobal ? d.global : d.local;
    out.push_back({{"type", "decision"}, {"t", d.time_s}, {"chosen", PolicyName(d.chosen)}, {"reason", d.reason},
                   {"local", EvalJson(d.local)}, {"global", EvalJson(d.global)}, {"astar", Points(c.astar_path)}});
    nlohmann::json f = nlohmann::json::array();
    for (const auto& [p, gain] : d.frontiers)
      f.push_back({std::round(p.x * 100) / 100, std::round(p.y * 100) / 100, std::round(gain * 100) / 100});
    out.back()["frontiers"] = std::move(f);
  }
  for (const GraphEdge& e : irm_.edges()) {
    const auto& a = irm_.nodes()[e.a];
    const auto& b = irm_.nodes()[e.b];
    // Grid edges run along grid paths, round walls; drawn straight, they are marked as such.
    if (e.alive && a.alive && b.alive)
      out.push_back({{"type", "overlay"}, {"style", e.grid ? "graph_edge_grid" : "graph_edge"}, {"points", Points({a.p, b.p})}});
  }
  std::vector<sim::Vec2> crumbs, frontiers;
  for (const auto& n : irm_.nodes())
    if (n.alive) (n.kind == NodeKind::kBreadcrumb ? crumbs : frontiers).push_back(n.p);
  out.push_back({{"type", "overlay"}, {"style", "breadcrumb"}, {"points", Points(crumbs)}});
  out.push_back({{"type", "overlay"}, {"style", "frontier"}, {"points", Points(frontiers)}});
  if (!recorded_->empty()) {
    const Decision& last = recorded_->back();
    if (!last.local.route.empty()) out.push_back({{"type", "overlay"}, {"style", "local_plan"}, {"points", Points(last.local.route)}});
    const PolicyEval& c = last.chosen == PolicyKind::kGlobal ? last.global : last.local;
    if (!c.astar_path.empty()) out.push_back({{"type", "overlay"}, {"style", "astar"}, {"points", Points(c.astar_path)}});
  }
  return out;
}

sim::VelocityCommand Planner::Guard(const sim::EpisodeState& state, sim::VelocityCommand cmd) const {
  auto points = ScanPoints(state.scan);
  double hx = 0, hy = 0;
  // Predict the motion in the robot's frame (the scan's frame) and test each pose's footprint.
  auto safe = [&](const sim::VelocityCommand& c) {
    const int steps = 4;
    const double dt = config_.exec.safety_horizon_s / steps;
    sim::Pose2 q{0, 0, 0};
    for (int k = 1; k <= steps; ++k) {
      const double phi = q.theta + 0.5 * c.omega_rps * dt;
      q = {q.x + c.v_mps * std::cos(phi) * dt, q.y + c.v_mps * std::sin(phi) * dt, q.theta + c.omega_rps * dt};
      const double cs = std::cos(q.theta), sn = std::sin(q.theta);
      for (const sim::Vec2 p : points) {
        const double dx = p.x - q.x, dy = p.y - q.y;
        if (std::fabs(cs * dx + sn * dy) < hx && std::fabs(-sn * dx + cs * dy) < hy) return false;
      }
    }
    return true;
  };
  const double turn_rate = cmd.omega_rps != 0.0 ? cmd.omega_rps : config_.exec.recovery_turn_rps;
  const sim::VelocityCommand options[] = {cmd, {0.0, turn_rate}, {-config_.exec.backoff_speed_mps, 0.0}, {0.0, -turn_rate}};
  // The full margin first; when the robot is already closer than that, smaller ones, so that
  // it can always move away rather than freeze.
  for (double margin : {config_.exec.safety_margin_m, config_.exec.safety_margin_m / 3, 0.0}) {
    hx = robot_.length_m / 2 + margin;
    hy = robot_.width_m / 2 + margin;
    for (const auto& o : options)
      if (safe(o)) return o;
  }
  // Already touching, or range noise puts points inside the footprint: judge the motions by the
  // points outside it now, the caller's first; failing that, the one that frees most points.
  const double b = config_.exec.backoff_speed_mps;
  const sim::VelocityCommand escapes[] = {cmd, {-b, 0.0}, {b, 0.0}, {-b, turn_rate}, {-b, -turn_rate}, {b, turn_rate}, {b, -turn_rate}};
  {
    const auto all = points;
    std::erase_if(points, [&](sim::Vec2 p) { return std::fabs(p.x) < hx && std::fabs(p.y) < hy; });
    if (points.size() < all.size())
      for (const auto& o : escapes)
        if (safe(o)) return o;
    points = all;
  }
  auto inside = [&](const sim::VelocityCommand& c) {
    const double dt = config_.exec.safety_horizon_s / 2;
    const double phi = 0.5 * c.omega_rps * dt;
    const sim::Pose2 q{c.v_mps * std::cos(phi) * dt, c.v_mps * std::sin(phi) * dt, c.omega_rps * dt};
    const double cs = std::cos(q.theta), sn = std::sin(q.theta);
    int count = 0;
    for (const sim::Vec2 p : points) {
      const double dx = p.x - q.x, dy = p.y - q.y;
      count += std::fabs(cs * dx + sn * dy) < hx && std::fabs(-sn * dx + cs * dy) < hy;
    }
    return count;
  };
  const sim::VelocityCommand* best = &escapes[0];
  int fewest = inside(*best);
  for (const auto& o : escapes)
    if (const int n = inside(o); n < fewest) {
      fewest = n;
      best = &o;
    }
  return *best;
}

sim::VelocityCommand Planner::Track(const sim::World& world, const sim::EpisodeState& state) {
  const sim::Pose2 pose = state.estimated_pose;
  const double now = state.time_s(world);
  // Stall: commanded to move for stall_time_s, yet the estimated pose has hardly changed
  // (pushing against something, wedged). Back off a little.
  const bool commanded = std::fabs(last_command_.v_mps) > 0.05 || std::fabs(last_command_.omega_rps) > 0.05;
  if (!commanded || stalled_since_s_ < 0.0) {
    stalled_since_s_ = commanded ? now : -1.0;
    stall_ref_ = pose;
  } else if (now - stalled_since_s_ >= config_.exec.stall_time_s) {
    const bool moved = sim::Norm(pose.position() - stall_ref_.position()) > 0.05 ||
                       std::fabs(sim::WrapAngle(pose.theta - stall_ref_.theta)) > 0.05;
    if (!moved && now >= backoff_until_s_) {
      backoff_until_s_ = now + config_.exec.backoff_time_s;
      ++stalls_;  // each stall in a row tries the next escape motion
      next_cycle_s_ = backoff_until_s_;  // plan afresh once free
    }
    stalled_since_s_ = now;
    stall_ref_ = pose;
  }
  if (now < backoff_until_s_) {
    // Straight back first; when that stalls too (wedged at an angle), back off turning either
    // way, then forward the same ways, then turn in place.
    const double b = config_.exec.backoff_speed_mps, w = config_.exec.recovery_turn_rps;
    const sim::VelocityCommand escapes[] = {{-b, 0}, {-b, w}, {-b, -w}, {b, 0}, {b, w}, {b, -w}, {0, w}, {0, -w}};
    return Guard(state, escapes[(stalls_ - 1) % 8]);
  }
  if (stalls_ > 0 && now - backoff_until_s_ > 5.0) stalls_ = 0;  // free for a while: start over

  if (path_.empty()) {
    // No plan: look around for a way by turning in place; where the robot is too near something
    // to turn, first move along its heading toward the side with more room.
    const sim::VelocityCommand turn{0.0, config_.exec.recovery_turn_rps};
    const sim::VelocityCommand g = Guard(state, turn);
    if (g.v_mps == turn.v_mps && g.omega_rps == turn.omega_rps) return g;
    double front = INFINITY, back = INFINITY;
    for (const sim::Vec2 p : ScanPoints(state.scan)) (p.x >= 0 ? front : back) = std::min(p.x >= 0 ? front : back, sim::Norm(p));
    return Guard(state, {front >= back ? config_.exec.backoff_speed_mps : -config_.exec.backoff_speed_mps, 0.0});
  }
  if (sim::Norm(path_.back() - pose.position()) < config_.exec.goal_reach_m) {
    path_.clear();
    next_cycle_s_ = 0.0;  // plan again at once
    return {0.0, 0.0};
  }
  // The rest of x_A* from the point nearest the robot.
  std::size_t nearest = 0;
  double best = INFINITY;
  for (std::size_t i = 0; i < path_.size(); ++i) {
    const double d = sim::Norm(path_[i] - pose.position());
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  std::vector<sim::Vec2> rest{pose.position()};
  rest.insert(rest.end(), path_.begin() + static_cast<std::ptrdiff_t>(std::min(nearest + 1, path_.size() - 1)), path_.end());
  // Receding horizon: x_kino is solved again every kino_period_s (and after each cycle); in
  // between, the robot plays the latest solution's controls on.
  sim::VelocityCommand cmd;
  const auto step = static_cast<std::size_t>(std::floor((now - kino_time_s_) / config_.kino.dt_s));
  if (kino_fresh_ || now - kino_time_s_ >= config_.exec.kino_period_s || kino_.controls.empty() ||
      step >= kino_.controls.size()) {
    kino_ = PlanKinodynamic(config_.kino, robot_, pose, state.odometry.v_mps, state.odometry.omega_rps, rest, costs_.get(),
                            &kino_);
    kino_time_s_ = now;
    kino_fresh_ = false;
    cmd = kino_.controls.front();
  } else {
    cmd = kino_.controls[step];
  }
  const sim::VelocityCommand guarded = Guard(state, cmd);
  if (guarded.v_mps != cmd.v_mps || guarded.omega_rps != cmd.omega_rps) {
    next_cycle_s_ = std::min(next_cycle_s_, now + 0.2);  // the plan ran into something: replan soon
    if (guarded_since_s_ < 0.0) guarded_since_s_ = now;
    if (now - guarded_since_s_ >= config_.exec.blocked_time_s) {
      // The plan cannot be followed: plan afresh, and after three such failures toward the
      // same goal give that goal up for a while.
      blocked_count_ = sim::Norm(goal_ - blocked_goal_) < config_.exec.blacklist_radius_m ? blocked_count_ + 1 : 1;
      blocked_goal_ = goal_;
      if (blocked_count_ >= 3) {
        blacklist_.emplace_back(goal_, now + config_.exec.blacklist_s);
        blocked_count_ = 0;
      }
      path_.clear();
      local_plan_.clear();
      guarded_since_s_ = -1.0;
    }
  } else {
    guarded_since_s_ = -1.0;
  }
  return guarded;
}

}  // namespace mldm::planner
