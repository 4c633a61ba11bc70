#include "planner/graph_disturbance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mldm::planner {

namespace {
constexpr double kEdgeMatch_m = 0.5;  // a dropped edge returns if either end moved farther than this
}  // namespace

void GraphDisturbance::Schedule(const GraphDisturbanceStep& step, double now_s) {
  if (step.drop) {
    pending_drop_ = true;
    drop_pick_ = std::clamp(step.drop_pick, 0.0, std::nextafter(1.0, 0.0));
  }
  if (step.hold_s > 0.0) hold_until_s_ = std::max(hold_until_s_, now_s + step.hold_s);
  if (step.spurious) pending_spurious_.push_back(step);
}

bool GraphDisturbance::Active() const {
  return pending_drop_ || hold_until_s_ >= 0.0 || !pending_spurious_.empty() || !dropped_nodes_.empty() ||
         !dropped_edges_.empty() || !spurious_.empty();
}

void GraphDisturbance::Perturb(std::vector<GraphUpdate>& updates, const GlobalIrm& irm, sim::Vec2 robot, double now_s,
                               double match_m, double reach_m) {
  const auto& nodes = irm.nodes();
  // Positions of the nodes the updates name: the graph's, and those the batch adds.
  auto position = [&](int id, sim::Vec2& out) {
    if (id >= 0 && id < static_cast<int>(nodes.size())) {
      out = nodes[id].p;
      return true;
    }
    for (const GraphUpdate& u : updates)
      if (u.kind == GraphUpdate::Kind::kAddNode && u.node.id == id) {
        out = u.node.p;
        return true;
      }
    return false;
  };

  // Spurious frontiers live until their time is up or the robot comes within reach.
  std::erase_if(spurious_, [&](const Live& s) {
    const bool known = s.id < static_cast<int>(nodes.size()) && nodes[s.id].alive;
    return now_s >= s.until_s || !known || sim::Norm(nodes[s.id].p - robot) <= reach_m;
  });

  if (hold_until_s_ >= 0.0) {
    if (now_s < hold_until_s_) {
      updates.clear();
      return;
    }
    hold_until_s_ = -1.0;
  }

  auto live_spurious = [&](int id) {
    return std::any_of(spurious_.begin(), spurious_.end(), [&](const Live& s) { return s.id == id; });
  };
  auto dropped_edge = [&](const GraphEdge& e) {
    sim::Vec2 a, b;
    if (!position(e.a, a) || !position(e.b, b)) return false;
    for (const auto& [p, q] : dropped_edges_)
      if ((sim::Norm(a - p) <= kEdgeMatch_m && sim::Norm(b - q) <= kEdgeMatch_m) ||
          (sim::Norm(a - q) <= kEdgeMatch_m && sim::Norm(b - p) <= kEdgeMatch_m))
        return true;
    return false;
  };
  std::erase_if(updates, [&](const GraphUpdate& u) {
    switch (u.kind) {
      case GraphUpdate::Kind::kAddNode:
        return u.node.kind == NodeKind::kFrontier &&
               std::any_of(dropped_nodes_.begin(), dropped_nodes_.end(),
                           [&](sim::Vec2 p) { return sim::Norm(p - u.node.p) <= match_m; });
      case GraphUpdate::Kind::kAddEdge: return dropped_edge(u.edge);
      case GraphUpdate::Kind::kRemoveNode: return live_spurious(u.node.id);
      case GraphUpdate::Kind::kRemoveEdge: return live_spurious(u.edge.a) || live_spurious(u.edge.b);
      case GraphUpdate::Kind::kUpdateNode: return false;
    }
    return false;
  });

  if (pending_drop_) {
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < updates.size(); ++i) {
      const GraphUpdate& u = updates[i];
      if ((u.kind == GraphUpdate::Kind::kAddNode && u.node.kind == NodeKind::kFrontier) || u.kind == GraphUpdate::Kind::kAddEdge)
        candidates.push_back(i);
    }
    if (!candidates.empty()) {
      const auto pick = candidates[static_cast<std::size_t>(drop_pick_ * static_cast<double>(candidates.size()))];
      const GraphUpdate& u = updates[pick];
      if (u.kind == GraphUpdate::Kind::kAddNode) {
        dropped_nodes_.push_back(u.node.p);
      } else {
        sim::Vec2 a, b;
        if (position(u.edge.a, a) && position(u.edge.b, b)) dropped_edges_.emplace_back(a, b);
      }
      updates.erase(updates.begin() + static_cast<std::ptrdiff_t>(pick));
      pending_drop_ = false;
    }
  }

  for (const GraphDisturbanceStep& s : pending_spurious_) {
    int next_id = static_cast<int>(nodes.size());
    for (const GraphUpdate& u : updates)
      if (u.kind == GraphUpdate::Kind::kAddNode) next_id = std::max(next_id, u.node.id + 1);
    // The breadcrumb nearest the robot, among the graph's and the batch's.
    int crumb = -1;
    sim::Vec2 crumb_p;
    double best = std::numeric_limits<double>::infinity();
    for (const GraphNode& n : nodes)
      if (n.alive && n.kind == NodeKind::kBreadcrumb && sim::Norm(n.p - robot) < best) {
        best = sim::Norm(n.p - robot);
        crumb = n.id;
        crumb_p = n.p;
      }
    for (const GraphUpdate& u : updates)
      if (u.kind == GraphUpdate::Kind::kAddNode && u.node.kind == NodeKind::kBreadcrumb && sim::Norm(u.node.p - robot) < best) {
        best = sim::Norm(u.node.p - robot);
        crumb = u.node.id;
        crumb_p = u.node.p;
      }
    if (crumb < 0) continue;
    GraphNode n{next_id, NodeKind::kFrontier, s.spurious_at, s.spurious_gain_m2, true};
    updates.push_back({GraphUpdate::Kind::kAddNode, n, {}});
    GraphEdge e{crumb, next_id, sim::Norm(s.spurious_at - crumb_p), 0.0, false, true, {}};
    updates.push_back({GraphUpdate::Kind::kAddEdge, {}, e});
    spurious_.push_back({next_id, now_s + s.spurious_life_s});
    ++spurious_added_;
  }
  pending_spurious_.clear();
}

}  // namespace mldm::planner
