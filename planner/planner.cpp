#include "planner/planner.h"

#include <algorithm>
#include <cmath>

#include "sim/input.h"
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

namespace {

const PlannerKind& KindOf(const PlannerConfig& config) {
  const PlannerKind* kind = FindPlannerKind(config.kind);
  if (!kind) throw sim::InputError("configuration", "planner.kind", config.kind, "expected " + PlannerKindList());
  return *kind;
}

}  // namespace

Planner::Planner(const PlannerConfig& config, const sim::World& world, std::uint64_t seed)
    : setup_(std::make_shared<const Setup>(Setup{
          config, {world.params().robot, world.params().lidar.range_m, world.params().terrain_sensor}})),
      state_(RobotMap(world.scenario().bounds_min - sim::Vec2{2, 2}, world.scenario().bounds_max + sim::Vec2{2, 2},
                      config.map)) {
  state_.selector = ClonedPtr<GoalSelector>(KindOf(config).make(config, seed));
}

sim::VelocityCommand Planner::Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) {
  if (scanned) state_.map.Integrate(state.estimated_pose, state.scan, setup_->model.lidar_range_m);
  if (!state.alive) return {};
  const double now = state.time_s(world);
  CycleClock& clock = state_.clock;
  bool planned = false;
  // Cycles come every cycle_s, sooner when a plan ends or is blocked, but never more often than
  // min_cycle_s: a goal that is reached again at once must not make the planner spin.
  if (now >= clock.next_s && now - clock.last_s >= setup_->config.exec.min_cycle_s) {
    Cycle(world, state);
    clock.last_s = now;
    clock.next_s = now + setup_->config.exec.cycle_s;
    planned = true;
  }
  if (scanned || planned) state_.tracker.command = Track(world, state);
  return state_.tracker.command;
}

void Planner::Cycle(const sim::World& world, const sim::EpisodeState& state) {
  const PlannerConfig& cfg = setup_->config;
  PlannerState& s = state_;
  ++s.clock.count;
  const double now = state.time_s(world);
  s.clock.now_s = now;
  std::erase_if(s.avoid.blacklist, [&](const auto& b) { return b.second <= now; });
  const sim::Vec2 r = state.estimated_pose.position();
  const sim::TerrainSensorParams& sensor = world.params().terrain_sensor;
  const double half = cfg.exec.window_m / 2;
  std::erase_if(s.avoid.nogo, [&](const auto& b) { return b.second <= now; });
  auto grid = std::make_shared<CostGrid>(s.map, state.terrain_belief, sensor, cfg.cost, r - sim::Vec2{half, half},
                                         r + sim::Vec2{half, half}, ClearanceReadUpTo(cfg, s.map.grid().resolution_m));
  grid->Block(s.avoid.nogo, cfg.exec.nogo_radius_m);
  s.plan.costs = std::move(grid);
  const CostGrid& costs = *s.plan.costs;
  FrontierParams frontier_params = cfg.frontier;
  frontier_params.source = s.selector->FrontierSource(cfg.frontier);
  auto frontiers = s.frontiers.Extract(s.map, frontier_params);
  // Once the map has no frontier left, what remains to do is covering it.
  const auto worth = [&](const Frontier& f) { return f.unknown_m2 >= cfg.global_irm.min_gain_m2; };
  if (frontier_params.source != "coverage" && std::none_of(frontiers.begin(), frontiers.end(), worth)) {
    frontier_params.source = "coverage";
    frontiers = s.frontiers.Extract(s.map, frontier_params);
  }
  const GridDistances distances = Dijkstra(costs, r);
  std::vector<GraphUpdate> updates =
      s.irm.ComputeUpdates(s.map, state.terrain_belief, sensor, r, frontiers, cfg.global_irm, &costs, &distances);
  if (s.graph_disturbance.Active())
    s.graph_disturbance.Perturb(updates, s.irm, r, now, cfg.global_irm.frontier_match_m, cfg.exec.goal_reach_m + 1.0);
  s.irm.Apply(updates);

  // The kind's choice.
  Decision d;
  d.time_s = now;
  PlanningCycle cycle(cfg, setup_->model, s, state, costs, distances);
  s.selector->Select(cycle, d);
  if (s.selector->HasGlobalLayer() && d.chosen == PolicyKind::kNone && s.irm.alive_frontiers() > 0) {
    // Frontiers remain but the graph reaches none inside the window (they were seen from afar
    // and never linked, say): route to the best of them over a cost grid of the whole map.
    d.global = cycle.FallbackGlobal();
    if (d.global.found) {
      d.chosen = PolicyKind::kGlobal;
      d.reason = "whole_map";
      s.selector->OnWholeMapPlan(d.global);
    }
    if (d.chosen == PolicyKind::kNone && !s.avoid.blacklist.empty()) {
      // Every frontier left has failed once: forgive them all and try again, rather than stop.
      s.avoid.blacklist.clear();
      d.global = cycle.FallbackGlobal();
      if (d.global.found) {
        d.chosen = PolicyKind::kGlobal;
        d.reason = "whole_map_retry";
      }
    }
  }
  if (d.chosen == PolicyKind::kNone) d.reason = "none";
  Activate(d.chosen, d.Chosen(), now);
  Watchdog(d, r, now);
  if (s.recording) {
    for (const GraphNode& n : s.irm.nodes())
      if (n.alive && n.kind == NodeKind::kFrontier) d.frontiers.emplace_back(n.p, n.gain_m2);
    if (s.record_irm) {
      std::vector<int> index(s.irm.nodes().size(), -1);
      for (std::size_t k = 0; k < s.irm.nodes().size(); ++k) {
        const GraphNode& n = s.irm.nodes()[k];
        if (!n.alive) continue;
        index[k] = static_cast<int>(d.irm_nodes.size());
        d.irm_nodes.push_back(n.p);
      }
      for (const GraphEdge& e : s.irm.edges())
        if (e.alive && index[static_cast<std::size_t>(e.a)] >= 0 && index[static_cast<std::size_t>(e.b)] >= 0)
          d.irm_edges.emplace_back(index[static_cast<std::size_t>(e.a)], index[static_cast<std::size_t>(e.b)]);
    }
    s.recorded.push_back(d);
  }
  s.last = std::move(d);
  // Until the next cycle only the tracker reads this grid, and only its clearances: keep those
  // alone, so that a snapshot taken before the next cycle holds a quarter of the bytes.
  s.plan.costs = std::make_shared<const CostGrid>(s.plan.costs->ClearanceField());
}

void Planner::Activate(PolicyKind kind, const PolicyEval& eval, double now) {
  ActivePlan& plan = state_.plan;
  const bool l2g = plan.active == PolicyKind::kLocal && kind == PolicyKind::kGlobal;
  const bool g2l = plan.active == PolicyKind::kGlobal && kind == PolicyKind::kLocal;
  if (l2g || g2l) {
    (l2g ? plan.switches_l2g : plan.switches_g2l) += 1;
    if (now - plan.last_switch_s <= kUndoneWithin_s) ++plan.switches_undone;
    plan.last_switch_s = now;
  }
  if (kind != PolicyKind::kNone) plan.active = kind;  // the last active policy, for switch counting
  if (kind == PolicyKind::kNone) {
    plan.path.clear();
    return;
  }
  plan.path = eval.astar_path;
  state_.tracker.kino = eval.kino;
  state_.tracker.kino_fresh = true;
  plan.goal = eval.astar_path.empty() ? eval.goal : eval.astar_path.back();
  plan.local_plan = kind == PolicyKind::kLocal ? eval.route : std::vector<sim::Vec2>{};
  plan.global_frontier = kind == PolicyKind::kGlobal ? eval.frontier : -1;
}

void Planner::StartRecording() {
  state_.recording = true;
  state_.recorded.clear();
}

void Planner::RecordIrmPerCycle(bool on) { state_.record_irm = on; }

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
  if (!state_.recording) return out;
  const GlobalIrm& irm = state_.irm;
  for (const Decision& d : state_.recorded) {
    const PolicyEval& c = d.Chosen();
    out.push_back({{"type", "decision"}, {"t", d.time_s}, {"chosen", PolicyName(d.chosen)}, {"reason", d.reason},
                   {"local", EvalJson(d.local)}, {"global", EvalJson(d.global)}, {"astar", Points(c.astar_path)}});
    nlohmann::json f = nlohmann::json::array();
    for (const auto& [p, gain] : d.frontiers)
      f.push_back({std::round(p.x * 100) / 100, std::round(p.y * 100) / 100, std::round(gain * 100) / 100});
    out.back()["frontiers"] = std::move(f);
    if (!d.irm_nodes.empty()) {
      nlohmann::json edges = nlohmann::json::array();
      for (const auto& [a, b] : d.irm_edges) edges.push_back({a, b});
      out.back()["irm"] = {{"nodes", Points(d.irm_nodes)}, {"edges", std::move(edges)}};
    }
  }
  for (const GraphEdge& e : irm.edges()) {
    const auto& a = irm.nodes()[e.a];
    const auto& b = irm.nodes()[e.b];
    // Grid edges run along grid paths, round walls; drawn straight, they are marked as such.
    if (e.alive && a.alive && b.alive)
      out.push_back({{"type", "overlay"}, {"style", e.grid ? "graph_edge_grid" : "graph_edge"}, {"points", Points({a.p, b.p})}});
  }
  std::vector<sim::Vec2> crumbs, frontiers;
  for (const auto& n : irm.nodes())
    if (n.alive) (n.kind == NodeKind::kBreadcrumb ? crumbs : frontiers).push_back(n.p);
  out.push_back({{"type", "overlay"}, {"style", "breadcrumb"}, {"points", Points(crumbs)}});
  out.push_back({{"type", "overlay"}, {"style", "frontier"}, {"points", Points(frontiers)}});
  if (!state_.recorded.empty()) {
    const Decision& last = state_.recorded.back();
    if (!last.local.route.empty()) out.push_back({{"type", "overlay"}, {"style", "local_plan"}, {"points", Points(last.local.route)}});
    const PolicyEval& c = last.Chosen();
    if (!c.astar_path.empty()) out.push_back({{"type", "overlay"}, {"style", "astar"}, {"points", Points(c.astar_path)}});
  }
  return out;
}

}  // namespace mldm::planner
