#include "planner/global_irm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace mldm::planner {

namespace {
constexpr double kViaSpacing = 2.0;  // metres between the via points of a grid edge
}  // namespace

bool LineFree(const RobotMap& map, sim::Vec2 a, sim::Vec2 b, double clearance_m) {
  const sim::Vec2 ab = b - a;
  const double len = sim::Norm(ab);
  const int samples = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
  const sim::Vec2 normal = len > 0 ? sim::Vec2{-ab.y / len, ab.x / len} * clearance_m : sim::Vec2{};
  for (int i = 0; i <= samples; ++i) {
    const double t = static_cast<double>(i) / samples;
    const sim::Vec2 p = a + ab * t;
    const CellState s = map.StateAt(p);
    if (s == CellState::kOccupied) return false;
    // The far end may be a frontier, which borders unknown space by definition.
    if (s == CellState::kUnknown && (1.0 - t) * len > 0.75) return false;
    if (map.StateAt(p + normal) == CellState::kOccupied || map.StateAt(p - normal) == CellState::kOccupied) return false;
  }
  return true;
}

double LineRisk(const sim::TerrainBelief& terrain, const sim::TerrainSensorParams& sensor, sim::Vec2 a, sim::Vec2 b,
                double unobserved) {
  const sim::Vec2 ab = b - a;
  const double len = sim::Norm(ab);
  const int samples = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
  const sim::GridSpec& g = terrain.grid();
  double sum = 0.0;
  for (int i = 0; i < samples; ++i) {
    const sim::Vec2 p = a + ab * ((i + 0.5) / samples);
    const int x = g.CellX(p.x), y = g.CellY(p.y);
    const double r = g.Contains(x, y) && terrain.Observed(x, y) ? terrain.PerceivedRisk(x, y, sensor) : unobserved;
    sum += r * (len / samples);
  }
  return sum;
}

std::size_t GlobalIrm::alive_frontiers() const {
  return static_cast<std::size_t>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const GraphNode& n) { return n.alive && n.kind == NodeKind::kFrontier; }));
}

std::vector<GraphUpdate> GlobalIrm::ComputeUpdates(const RobotMap& map, const sim::TerrainBelief& terrain,
                                                   const sim::TerrainSensorParams& sensor, sim::Vec2 robot,
                                                   const std::vector<Frontier>& frontiers, const GlobalIrmParams& p,
                                                   const CostGrid* costs, const GridDistances* distances) const {
  std::vector<GraphUpdate> out;
  int next_id = static_cast<int>(nodes_.size());
  auto edge_to = [&](int a_id, sim::Vec2 a, int b_id, sim::Vec2 b) {
    GraphEdge e{a_id, b_id, sim::Norm(b - a), LineRisk(terrain, sensor, a, b, 0.2), false, true, {}};
    out.push_back({GraphUpdate::Kind::kAddEdge, {}, e});
  };
  auto has_edge = [&](int a, int b) {
    if (a >= static_cast<int>(adjacency_.size())) return false;
    for (int ei : adjacency_[a])
      if ((edges_[ei].a == a && edges_[ei].b == b) || (edges_[ei].a == b && edges_[ei].b == a)) return true;
    return false;
  };
  // Grid path length from the robot to q, when q is in the window and reachable.
  // The grid path from the robot to q (or to the reachable cell nearest q): its via points and length.
  auto snapped = [&](sim::Vec2 q) -> std::int64_t {
    return costs && distances ? ReachableCellNear(costs->grid(), *distances, q, p.reach_tolerance_m) : -1;
  };
  auto via = [&](sim::Vec2 q) {
    const std::int64_t c = snapped(q);
    if (c < 0) return std::vector<sim::Vec2>{};
    const sim::GridSpec& g = costs->grid();
    return GridPath(g, *distances, g.Center(static_cast<int>(c % g.nx), static_cast<int>(c / g.nx)), kViaSpacing);
  };
  auto grid_length = [&](sim::Vec2 q) -> double {
    const std::int64_t c = snapped(q);
    if (c < 0) return INFINITY;
    const sim::GridSpec& g = costs->grid();
    return distances->length[static_cast<std::size_t>(c)] +
           sim::Norm(q - g.Center(static_cast<int>(c % g.nx), static_cast<int>(c / g.nx)));
  };

  // Breadcrumbs: one wherever the robot is farther than the spacing from all of them.
  bool near = false;
  for (const auto& n : nodes_)
    near = near || (n.alive && n.kind == NodeKind::kBreadcrumb && sim::Norm(n.p - robot) < p.breadcrumb_spacing_m);
  std::vector<std::pair<int, sim::Vec2>> crumbs;  // alive breadcrumbs, existing and new
  for (const auto& n : nodes_)
    if (n.alive && n.kind == NodeKind::kBreadcrumb) crumbs.emplace_back(n.id, n.p);
  int robot_crumb = -1;  // the breadcrumb the robot stands by
  if (!near) {
    GraphNode n{next_id++, NodeKind::kBreadcrumb, robot, 0.0, true};
    out.push_back({GraphUpdate::Kind::kAddNode, n, {}});
    for (const auto& [id, q] : crumbs) {
      if (sim::Norm(q - robot) <= p.breadcrumb_link_m && LineFree(map, robot, q, p.line_clearance_m)) {
        edge_to(n.id, robot, id, q);
      } else if (const double len = grid_length(q); std::isfinite(len) && len <= 2 * p.breadcrumb_link_m) {
        GraphEdge e{n.id, id, len, LineRisk(terrain, sensor, robot, q, 0.2), true, true, via(q)};
        out.push_back({GraphUpdate::Kind::kAddEdge, {}, e});
      }
    }
    crumbs.emplace_back(n.id, robot);
    robot_crumb = n.id;
  } else {
    double best = INFINITY;
    for (const auto& [id, q] : crumbs)
      if (const double d = sim::Norm(q - robot); d < best) {
        best = d;
        robot_crumb = id;
      }
  }

  // Edges near the robot whose line the map now blocks (a fence come into view, say).
  for (const auto& e : edges_) {
    if (!e.alive || e.grid) continue;
    const GraphNode& a = nodes_[e.a];
    const GraphNode& b = nodes_[e.b];
    if (!a.alive || !b.alive) continue;
    if (sim::Norm(a.p - robot) > p.frontier_link_m && sim::Norm(b.p - robot) > p.frontier_link_m) continue;
    if (!LineFree(map, a.p, b.p, p.line_clearance_m)) out.push_back({GraphUpdate::Kind::kRemoveEdge, {}, e});
  }

  // Frontiers: match to known frontier nodes, add the new, remove the vanished.
  std::vector<std::uint8_t> matched(nodes_.size(), 0);
  for (const Frontier& f : frontiers) {
    if (f.unknown_m2 < p.min_gain_m2) continue;
    int best = -1;
    double best_d = p.frontier_match_m;
    for (const auto& n : nodes_) {
      if (!n.alive || n.kind != NodeKind::kFrontier || matched[n.id]) continue;
      const double d = sim::Norm(n.p - f.goal);
      if (d < best_d) {
        best_d = d;
        best = n.id;
      }
    }
    int id = best;
    sim::Vec2 pos = f.goal;
    if (best >= 0) {
      matched[best] = 1;
      // The frontier recedes as the robot approaches: follow it, keeping the node's identity.
      if (nodes_[best].gain_m2 != f.unknown_m2 || !(nodes_[best].p == f.goal)) {
        GraphNode n = nodes_[best];
        n.gain_m2 = f.unknown_m2;
        n.p = f.goal;
        out.push_back({GraphUpdate::Kind::kUpdateNode, n, {}});
      }
      // Refresh its grid link to the robot's breadcrumb when the robot can reach it around corners.
      if (robot_crumb >= 0 && robot_crumb < static_cast<int>(nodes_.size())) {
        const double len = grid_length(f.goal) + sim::Norm(nodes_[robot_crumb].p - robot);
        if (std::isfinite(len)) {
          bool current = false;
          for (int ei : adjacency_[best]) {
            const GraphEdge& e = edges_[ei];
            if (!e.grid) continue;
            if ((e.a == robot_crumb || e.b == robot_crumb) && std::fabs(e.length_m - len) < 1.0) current = true;
            else out.push_back({GraphUpdate::Kind::kRemoveEdge, {}, e});
          }
          if (!current) {
            GraphEdge e{robot_crumb, best, len, LineRisk(terrain, sensor, nodes_[robot_crumb].p, f.goal, 0.2), true, true,
                        via(f.goal)};
            out.push_back({GraphUpdate::Kind::kAddEdge, {}, e});
          }
        }
      }
      if (best < static_cast<int>(adjacency_.size()) && !adjacency_[best].empty()) continue;
    } else {
      GraphNode n{next_id++, NodeKind::kFrontier, f.goal, f.unknown_m2, true};
      out.push_back({GraphUpdate::Kind::kAddNode, n, {}});
      id = n.id;
      if (robot_crumb >= 0) {
        const sim::Vec2 crumb = robot_crumb < static_cast<int>(nodes_.size()) ? nodes_[robot_crumb].p : robot;
        const double len = grid_length(f.goal) + sim::Norm(crumb - robot);
        if (std::isfinite(len)) {
          GraphEdge e{robot_crumb, id, len, LineRisk(terrain, sensor, crumb, f.goal, 0.2), true, true, via(f.goal)};
          out.push_back({GraphUpdate::Kind::kAddEdge, {}, e});
        }
      }
    }
    for (const auto& [cid, q] : crumbs)
      if (sim::Norm(q - pos) <= p.frontier_link_m && !has_edge(id, cid) && LineFree(map, q, pos, p.line_clearance_m))
        edge_to(cid, q, id, pos);
  }
  for (const auto& n : nodes_)
    if (n.alive && n.kind == NodeKind::kFrontier && !matched[n.id]) out.push_back({GraphUpdate::Kind::kRemoveNode, n, {}});
  return out;
}

void GlobalIrm::Apply(const std::vector<GraphUpdate>& updates) {
  auto valid = [&](int id) { return id >= 0 && id < static_cast<int>(nodes_.size()) && nodes_[id].alive; };
  for (const GraphUpdate& u : updates) {
    switch (u.kind) {
      case GraphUpdate::Kind::kAddNode: {
        const int id = u.node.id;
        if (id < 0 || id < static_cast<int>(nodes_.size())) break;  // stale or duplicate: ignored
        while (static_cast<int>(nodes_.size()) < id) {                // ids skipped by a dropped update
          nodes_.push_back({static_cast<int>(nodes_.size()), NodeKind::kBreadcrumb, {}, 0.0, false});
          adjacency_.emplace_back();
        }
        nodes_.push_back(u.node);
        adjacency_.emplace_back();
        break;
      }
      case GraphUpdate::Kind::kRemoveNode:
        if (valid(u.node.id)) {
          nodes_[u.node.id].alive = false;
          adjacency_[u.node.id].clear();
        }
        break;
      case GraphUpdate::Kind::kUpdateNode:
        if (valid(u.node.id)) {
          nodes_[u.node.id].gain_m2 = u.node.gain_m2;
          nodes_[u.node.id].p = u.node.p;
        }
        break;
      case GraphUpdate::Kind::kAddEdge:
        if (valid(u.edge.a) && valid(u.edge.b) && u.edge.a != u.edge.b) {
          edges_.push_back(u.edge);
          adjacency_[u.edge.a].push_back(static_cast<int>(edges_.size()) - 1);
          adjacency_[u.edge.b].push_back(static_cast<int>(edges_.size()) - 1);
        }
        break;
      case GraphUpdate::Kind::kRemoveEdge:
        for (int end : {u.edge.a, u.edge.b}) {
          if (!valid(end)) continue;
          auto& adj = adjacency_[end];
          adj.erase(std::remove_if(adj.begin(), adj.end(),
                                   [&](int ei) {
                                     GraphEdge& e = edges_[ei];
                                     const bool match = e.grid == u.edge.grid && ((e.a == u.edge.a && e.b == u.edge.b) ||
                                                                                  (e.a == u.edge.b && e.b == u.edge.a));
                                     if (match) e.alive = false;
                                     return match;
                                   }),
                    adj.end());
        }
        break;
    }
  }
}

GlobalIrm::Paths GlobalIrm::ShortestPaths(const RobotMap& map, sim::Vec2 from, double risk_weight,
                                          const GlobalIrmParams& p) const {
  return ShortestPathsFrom(map, from, risk_weight, p, nullptr, nullptr);
}

GlobalIrm::Paths GlobalIrm::ShortestPaths(const RobotMap& map, sim::Vec2 from, double risk_weight, const GlobalIrmParams& p,
                                          const CostGrid& costs, const GridDistances& distances) const {
  return ShortestPathsFrom(map, from, risk_weight, p, &costs, &distances);
}

GlobalIrm::Paths GlobalIrm::ShortestPathsFrom(const RobotMap& map, sim::Vec2 from, double risk_weight,
                                              const GlobalIrmParams& p, const CostGrid* costs,
                                              const GridDistances* distances) const {
  const std::size_t n = nodes_.size();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Paths out{std::vector<double>(n, kInf), std::vector<double>(n, kInf), std::vector<double>(n, kInf), std::vector<int>(n, -1),
            std::vector<int>(n, -1)};
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  // Whether each node lies in the cost grid's window, worked out once (edges ask it of both ends).
  thread_local std::vector<std::uint8_t> inside;
  inside.assign(n, 0);
  if (costs)
    for (const auto& node : nodes_)
      inside[static_cast<std::size_t>(node.id)] =
          costs->grid().Contains(costs->grid().CellX(node.p.x), costs->grid().CellY(node.p.y));
  auto in_window = [&](int id) { return inside[static_cast<std::size_t>(id)] != 0; };
  for (const auto& node : nodes_) {
    if (!node.alive) continue;
    if (costs && distances) {
      const sim::GridSpec& g = costs->grid();
      const int x = g.CellX(node.p.x), y = g.CellY(node.p.y);
      if (g.Contains(x, y)) {
        // Inside the window the grid decides: reachable around walls (at the node's cell or
        // within the tolerance of it), or only through the graph.
        const std::int64_t c = ReachableCellNear(g, *distances, node.p, p.reach_tolerance_m);
        if (c < 0) continue;
        const auto i = static_cast<std::size_t>(c);
        const double extra = sim::Norm(node.p - g.Center(static_cast<int>(c % g.nx), static_cast<int>(c / g.nx)));
        out.cost[node.id] = distances->cost[i] + extra;
        out.length[node.id] = distances->length[i] + extra;
        out.risk[node.id] = 0.0;
        open.push({out.cost[node.id], node.id});
        continue;
      }
    }
    const double reach = node.kind == NodeKind::kBreadcrumb ? p.breadcrumb_link_m : p.frontier_link_m;
    const double d = sim::Norm(node.p - from);
    if (d > reach || !LineFree(map, from, node.p, p.line_clearance_m)) continue;
    out.cost[node.id] = out.length[node.id] = d;
    out.risk[node.id] = 0.0;
    open.push({d, node.id});
  }
  while (!open.empty()) {
    const auto [c, id] = open.top();
    open.pop();
    if (c > out.cost[id]) continue;
    if (nodes_[id].kind == NodeKind::kFrontier) continue;  // frontiers are leaves
    for (int ei : adjacency_[id]) {
      const GraphEdge& e = edges_[ei];
      const int other = e.a == id ? e.b : e.a;
      if (!nodes_[other].alive) continue;
      // Inside the window the grid decides reachability: straight edges there are not trusted,
      // grid edges are (they were measured along grid paths, which may leave the window).
      if (costs && !e.grid && in_window(id) && in_window(other)) continue;
      // Straight edges: lengths from the nodes' current positions (frontier nodes move as
      // frontiers recede); grid edges: the grid path's length, never shorter than the line.
      const double line = sim::Norm(nodes_[other].p - nodes_[id].p);
      const double length = e.grid ? std::max(e.length_m, line) : line;
      const double nc = c + length + risk_weight * e.risk;
      if (nc < out.cost[other] || (nc == out.cost[other] && id < out.parent[other])) {
        out.cost[other] = nc;
        out.length[other] = out.length[id] + length;
        out.risk[other] = out.risk[id] + e.risk;
        out.parent[other] = id;
        out.parent_edge[other] = ei;
        open.push({nc, other});
      }
    }
  }
  return out;
}

std::vector<sim::Vec2> GlobalIrm::PathTo(const Paths& paths, sim::Vec2 from, int target,
                                         std::vector<double>* risk_to_go) const {
  std::vector<sim::Vec2> reversed;
  std::vector<double> risks;
  const double total = paths.risk[target];
  for (int id = target; id >= 0; id = paths.parent[id]) {
    reversed.push_back(nodes_[id].p);
    risks.push_back(total - paths.risk[id]);
    const int ei = paths.parent_edge[id];
    if (ei < 0) continue;
    // The edge's via points, from id's end back to the parent's.
    const GraphEdge& e = edges_[ei];
    const std::size_t m = e.via.size();
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t j = e.a == id ? k : m - 1 - k;  // via runs from a to b
      reversed.push_back(e.via[j]);
      const double frac = static_cast<double>(k + 1) / static_cast<double>(m + 1);
      risks.push_back(total - paths.risk[id] + frac * e.risk);
    }
  }
  reversed.push_back(from);
  risks.push_back(total);
  if (risk_to_go) risk_to_go->assign(risks.rbegin(), risks.rend());
  return {reversed.rbegin(), reversed.rend()};
}

}  // namespace mldm::planner
