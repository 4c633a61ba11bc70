#include "planner/planning_cycle.h"

#include <algorithm>
#include <cmath>

#include "planner/local_policy.h"

namespace mldm::planner {

bool Avoidance::Blacklisted(sim::Vec2 p, double now, double radius) const {
  for (const auto& [q, until] : blacklist)
    if (now < until && sim::Norm(p - q) < radius) return true;
  return false;
}

void Avoidance::GiveUp(sim::Vec2 goal, double now, double period_s, double radius, int max_doublings) {
  auto it = std::find_if(failures.begin(), failures.end(), [&](const auto& f) { return sim::Norm(f.first - goal) < radius; });
  if (it == failures.end()) {
    failures.emplace_back(goal, 0);
    it = failures.end() - 1;
  }
  const int doublings = std::min(it->second, std::max(0, max_doublings));
  ++it->second;
  blacklist.emplace_back(goal, now + period_s * std::ldexp(1.0, doublings));
}

PlanningCycle::PlanningCycle(const PlannerConfig& config, const RobotModel& model, PlannerState& state,
                             const sim::EpisodeState& episode, const CostGrid& costs, const GridDistances& distances)
    : config_(config), model_(model), state_(state), episode_(episode), costs_(costs), distances_(distances) {}

bool PlanningCycle::Blacklisted(sim::Vec2 p) const {
  return state_.avoid.Blacklisted(p, now(), config_.exec.blacklist_radius_m);
}

const GlobalIrm::Paths& PlanningCycle::GraphPaths() {
  if (!paths_)
    paths_ = state_.irm.ShortestPaths(state_.map, robot(), config_.global.risk_weight, config_.global_irm, costs_, distances_);
  return *paths_;
}

bool PlanningCycle::PlanTo(const std::vector<sim::Vec2>& route, PolicyEval& eval, double risk_beyond) {
  return PlanOn(costs_, route, eval, risk_beyond);
}

bool PlanningCycle::PlanOn(const CostGrid& costs, const std::vector<sim::Vec2>& route, PolicyEval& eval,
                           double risk_beyond) {
  const sim::Pose2 pose = episode_.estimated_pose;
  // The farthest point of the route inside the cost window that A* can reach, trying at most
  // four from the far end back.
  int attempts = 0;
  for (int i = static_cast<int>(route.size()) - 1; i >= 0 && attempts < 4; --i) {
    const sim::Vec2 goal = route[static_cast<std::size_t>(i)];
    if (costs.BlockedAt(goal) || Blacklisted(goal)) continue;
    if (sim::Norm(goal - pose.position()) < config_.exec.goal_reach_m) continue;  // already there: no plan
    ++attempts;
    auto a = Astar(costs, pose.position(), goal);
    if (!a) continue;
    eval.astar_path = std::move(a->path);
    // J: the risk along x_A*, plus (global) the graph's risk beyond its end.
    eval.risk = PathRisk(costs, eval.astar_path) + risk_beyond;
    eval.kino = PlanKinodynamic(config_.kino, model_.robot, pose, episode_.odometry.v_mps, episode_.odometry.omega_rps,
                                eval.astar_path, &costs);
    eval.discrepancy = eval.kino.discrepancy_m;
    return true;
  }
  return false;
}

PolicyEval PlanningCycle::EvaluateLocal() {
  PolicyEval e;
  const sim::Vec2 r = robot();
  const LocalIrm irm(state_.map, costs_, r, config_.local_irm);
  LocalPolicy pol = SolveLocalPolicy(irm, r, config_.local);
  // Keep the current local plan unless the new one is clearly better: replanning from scratch
  // every cycle would make the robot dither between near-equal plans.
  const std::vector<sim::Vec2>& current = state_.plan.local_plan;
  if (state_.plan.active == PolicyKind::kLocal && !current.empty()) {
    std::vector<sim::Vec2> rest{r};
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < current.size(); ++i)
      if (sim::Norm(current[i] - r) < sim::Norm(current[nearest] - r)) nearest = i;
    rest.insert(rest.end(), current.begin() + static_cast<std::ptrdiff_t>(nearest), current.end());
    const double kept = PathUtility(irm, rest, config_.local);
    bool clear = true;
    for (const auto& p : rest) clear = clear && !costs_.BlockedAt(p);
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
  e.found = PlanTo(pol.path, e, 0.0);
  if (e.found) e.route = pol.path;
  return e;
}

PolicyEval PlanningCycle::EvaluateGlobal(const GlobalQuery& query) {
  const sim::Vec2 r = robot();
  const GlobalIrm::Paths& paths = GraphPaths();
  const GlobalIrm& irm = state_.irm;
  // Candidate frontiers by score, best first (Eq. 2: the reward collected at the frontier after
  // length / step steps; HFE's one-step look-ahead scores gain per metre instead).
  struct Candidate {
    double score, utility;
    int id;
  };
  std::vector<Candidate> candidates;
  for (const GraphNode& n : irm.nodes()) {
    if (!n.alive || n.kind != NodeKind::kFrontier || !std::isfinite(paths.cost[n.id])) continue;
    if (query.frontier >= 0 && n.id != query.frontier) continue;
    if (query.frontier < 0 && !query.near_frontiers && sim::Norm(n.p - r) < config_.global.min_distance_m) continue;
    if (Blacklisted(n.p)) continue;
    const double length = paths.length[n.id];
    const double utility = n.gain_m2 * std::pow(config_.global.discount, length / config_.global.step_m);
    double score = query.gain_per_metre ? n.gain_m2 / (length + 1.0) : utility;
    if (n.id == state_.plan.global_frontier) score *= 1.0 + config_.exec.keep_margin;  // hysteresis, as for local plans
    candidates.push_back({score, utility, n.id});
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  PolicyEval e;
  for (std::size_t c = 0; c < candidates.size() && c < 3; ++c) {
    const int f = candidates[c].id;
    std::vector<double> risk_to_go;
    const std::vector<sim::Vec2> route = irm.PathTo(paths, r, f, &risk_to_go);
    PolicyEval trial;
    trial.frontier = f;
    trial.utility = candidates[c].utility;
    trial.goal = irm.nodes()[f].p;
    // x_A* goes to the farthest point of the route (the frontier, else a node or a via point of
    // a grid edge on the way) that the grid reaches inside the window, exactly or within the
    // goal tolerance (a frontier may sit too near a wall for the footprint), and that is not
    // already reached; the graph's risk beyond it is added to J.
    if (PlanAlongRoute(costs_, distances_, route, 1, &risk_to_go, 8, trial) >= 0) {
      trial.route.assign(route.begin() + 1, route.end());
      return trial;
    }
    // Unreachable for now.
    state_.avoid.GiveUp(trial.goal, now(), config_.exec.blacklist_s / 2, config_.exec.blacklist_radius_m,
                        config_.exec.blacklist_doublings);
    if (c == 0) e = trial;  // report the best candidate even if it failed
  }
  return e;
}

int PlanningCycle::PlanAlongRoute(const CostGrid& costs, const GridDistances& distances, const std::vector<sim::Vec2>& route,
                                  std::size_t first, const std::vector<double>* risk_to_go, std::size_t max_depth,
                                  PolicyEval& eval) {
  const sim::Vec2 r = robot();
  for (std::size_t i = route.size(); i-- > first;) {
    const auto q = ReachableNear(costs.grid(), distances, route[i], config_.global_irm.reach_tolerance_m);
    if (!q || sim::Norm(*q - r) < config_.exec.goal_reach_m) continue;
    eval.found = PlanOn(costs, {*q}, eval, risk_to_go ? (*risk_to_go)[i] : 0.0);
    if (eval.found) return static_cast<int>(i);
    if (route.size() - i >= max_depth) break;  // no attempts deeper than this from the far end
  }
  return -1;
}

PolicyEval PlanningCycle::FallbackGlobal() {
  PolicyEval e;
  const sim::Vec2 r = robot();
  FallbackPlan& fb = state_.fallback;
  // The route of the last whole-map plan, while its frontier lasts: x_A* to its farthest point
  // the window reaches, as for graph routes; the whole map is searched again only when that fails.
  const auto& nodes = state_.irm.nodes();
  if (!fb.route.empty() && now() < fb.until_s && fb.frontier < static_cast<int>(nodes.size()) && nodes[fb.frontier].alive &&
      !Blacklisted(nodes[fb.frontier].p)) {
    e.frontier = fb.frontier;
    e.goal = nodes[fb.frontier].p;
    e.utility = fb.utility;
    const int i = PlanAlongRoute(costs_, distances_, fb.route, 0, nullptr, fb.route.size(), e);
    if (i >= 0) {
      e.route.assign(fb.route.begin() + i, fb.route.end());
      return e;
    }
    e = PolicyEval{};
  }
  fb.route.clear();
  const sim::GridSpec& mg = state_.map.grid();
  // Optimistic, as exploration planners are: unknown cells may be crossed, at a cost.
  CostParams optimistic = config_.cost;
  optimistic.unknown_passable = true;
  CostGrid costs(state_.map, episode_.terrain_belief, model_.terrain_sensor, optimistic, mg.origin,
                 mg.origin + sim::Vec2{mg.nx * mg.resolution_m, mg.ny * mg.resolution_m},
                 ClearanceReadUpTo(config_, mg.resolution_m));
  costs.Block(state_.avoid.nogo, config_.exec.nogo_radius_m);
  const GridDistances distances = Dijkstra(costs, r);
  const sim::GridSpec& g = costs.grid();
  double best = 0.0;
  sim::Vec2 target;
  for (const GraphNode& n : nodes) {
    if (!n.alive || n.kind != NodeKind::kFrontier || Blacklisted(n.p)) continue;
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
  e.found = PlanOn(costs, {target}, e, 0.0);
  if (e.found) {
    fb.route = GridPath(g, distances, target, 2.0);
    fb.route.push_back(target);
    e.route = fb.route;
    fb.frontier = e.frontier;
    fb.utility = best;
    fb.until_s = now() + 60.0;
  }
  return e;
}

bool CommittedFrontier::Keep(PlanningCycle& cycle, double reach_m, GlobalQuery query, PolicyEval& out) {
  if (frontier < 0) return false;
  const auto& nodes = cycle.irm().nodes();
  const bool alive = frontier < static_cast<int>(nodes.size()) && nodes[frontier].alive;
  if (alive) goal = nodes[frontier].p;  // frontiers recede as they are approached
  if (alive && sim::Norm(goal - cycle.robot()) > reach_m) {
    query.frontier = frontier;
    out = cycle.EvaluateGlobal(query);
    if (out.found) return true;
  }
  frontier = -1;
  return false;
}

bool CommittedFrontier::Pursue(PlanningCycle& cycle, double reach_m, GlobalQuery query, Decision& d) {
  if (!Keep(cycle, reach_m, query, d.global)) return false;
  d.chosen = PolicyKind::kGlobal;
  d.reason = "committed";
  return true;
}

}  // namespace mldm::planner
