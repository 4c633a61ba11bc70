/// @file
/// The global IRM: a graph of breadcrumb nodes along the travelled path and frontier nodes
/// where known free space meets unknown space, with edges that carry path length and risk.
/// Every change to the graph is a GraphUpdate, computed from the map by ComputeUpdates and
/// applied by Apply: that is the one place the stress tester perturbs (dropping, delaying or
/// inventing updates) before they reach the planner.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "planner/astar.h"
#include "planner/frontier.h"

namespace mldm::planner {

enum class NodeKind : std::uint8_t { kBreadcrumb, kFrontier };

struct GraphNode {
  int id = -1;
  NodeKind kind = NodeKind::kBreadcrumb;
  sim::Vec2 p;
  double gain_m2 = 0.0;  ///< frontiers: expected coverage gain
  bool alive = true;
};

struct GraphEdge {
  int a = -1, b = -1;
  double length_m = 0.0;
  double risk = 0.0;  ///< rho_ab: perceived risk integrated along the edge (risk x metres)
  bool grid = false;  ///< its length is a grid path's (around walls), not a straight line's
  bool alive = true;
  std::vector<sim::Vec2> via;  ///< grid edges: points along the grid path from a to b, about every 2 m
};

struct GraphUpdate {
  enum class Kind : std::uint8_t { kAddNode, kRemoveNode, kUpdateNode, kAddEdge, kRemoveEdge };
  Kind kind;
  GraphNode node;  ///< kAddNode (id assigned), kRemoveNode (id), kUpdateNode (id, position, gain)
  GraphEdge edge;  ///< kAddEdge / kRemoveEdge
};

struct GlobalIrmParams {
  double breadcrumb_spacing_m = 3.0;  ///< a breadcrumb when the robot is this far from all others
  double breadcrumb_link_m = 6.0;     ///< link breadcrumbs within this distance if the line is free
  double frontier_link_m = 14.0;      ///< link a frontier to breadcrumbs within this distance (beyond the map's trace range)
  double frontier_match_m = 2.0;      ///< a new frontier this close to a known one updates it
  double line_clearance_m = 0.4;      ///< a free line keeps this far from occupied cells (sampled)
  double min_gain_m2 = 2.0;           ///< frontiers of less gain are dropped
  double reach_tolerance_m = 1.5;     ///< a node whose own cell the footprint cannot reach (a frontier by a
                                      ///< wall) is reached at the nearest reachable cell this near
};

class GlobalIrm {
 public:
  const std::vector<GraphNode>& nodes() const { return nodes_; }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  std::size_t alive_frontiers() const;

  /// The updates that would bring the graph in line with the map, the robot's position and the
  /// current frontiers.
  /// With a cost grid and the robot's grid distances, nodes inside the window are also linked to
  /// the robot's breadcrumb along grid paths, so that what the robot can reach around corners is
  /// connected even where no straight line is free.
  std::vector<GraphUpdate> ComputeUpdates(const RobotMap& map, const sim::TerrainBelief& terrain,
                                          const sim::TerrainSensorParams& sensor, sim::Vec2 robot,
                                          const std::vector<Frontier>& frontiers, const GlobalIrmParams& params,
                                          const CostGrid* costs = nullptr, const GridDistances* distances = nullptr) const;
  /// Applies updates in order. Node ids are assigned here, in order, so the same updates give
  /// the same graph.
  void Apply(const std::vector<GraphUpdate>& updates);

  /// Shortest paths (by length plus risk_weight * risk) from `from` over the graph, entering it
  /// at breadcrumbs within reach of `from` along a free line. Distances by node id; infinity
  /// where unreachable; `parent` gives the predecessor (-1 for an entry node).
  struct Paths {
    std::vector<double> cost, length, risk;
    std::vector<int> parent;
    std::vector<int> parent_edge;  ///< the edge from the parent (-1 for an entry node)
  };
  Paths ShortestPaths(const RobotMap& map, sim::Vec2 from, double risk_weight, const GlobalIrmParams& params) const;
  /// The same, entering the graph at every node inside the cost grid's window at its grid
  /// distance from `from` (exact, around walls), and at nodes outside by free lines as above.
  Paths ShortestPaths(const RobotMap& map, sim::Vec2 from, double risk_weight, const GlobalIrmParams& params,
                      const CostGrid& costs, const GridDistances& distances) const;
  /// The route from `from` to `target`: node positions from the entry node on, with the via
  /// points of grid edges in between. With risk_to_go, also the graph's risk from each point
  /// to the target (0 for `from`'s entry, as the grid measures that part).
  std::vector<sim::Vec2> PathTo(const Paths& paths, sim::Vec2 from, int target,
                                std::vector<double>* risk_to_go = nullptr) const;

 private:
  Paths ShortestPathsFrom(const RobotMap& map, sim::Vec2 from, double risk_weight, const GlobalIrmParams& params,
                          const CostGrid* costs, const GridDistances* distances) const;
  std::vector<GraphNode> nodes_;  ///< index = id
  std::vector<GraphEdge> edges_;
  std::vector<std::vector<int>> adjacency_;  ///< edge indices per node
};

/// True when the straight line a->b keeps line_clearance_m from occupied cells of the map and
/// crosses no unknown cell (checked along the line and two parallels offset by the clearance).
bool LineFree(const RobotMap& map, sim::Vec2 a, sim::Vec2 b, double clearance_m);
/// Perceived risk integrated along the line (risk x metres), unobserved cells at `unobserved`.
double LineRisk(const sim::TerrainBelief& terrain, const sim::TerrainSensorParams& sensor, sim::Vec2 a, sim::Vec2 b,
                double unobserved);

}  // namespace mldm::planner
