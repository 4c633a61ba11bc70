/// @file
/// Obstacle- and risk-aware A* on a cost grid cut from the robot's map around a region: the
/// x_A* of the paper (Section III-B). Cells too close to occupied ones (the footprint's
/// half width plus a margin) or too risky are blocked; others cost their length times
/// 1 + risk_weight * CVaR risk + a clearance penalty.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "planner/robot_map.h"
#include "sim/params.h"
#include "sim/terrain_belief.h"

namespace mldm::planner {

struct CostParams {
  double hard_clearance_m = 0.5;    ///< centre closer than this to an occupied cell's centre: blocked (half the width, 0.35, plus 0.15;
                                    ///< a wall face may lie up to half a cell nearer: the safety layer guards that, and 1.6 m cave passages stay open)
  double soft_clearance_m = 1.2;    ///< closer than this: penalized
  double clearance_weight = 1.5;    ///< penalty at the hard limit, falling linearly to 0 at the soft one
  double risk_weight = 4.0;         ///< cost multiplier per unit of CVaR risk
  double max_risk = 0.9;            ///< riskier cells are blocked (near-lethal only; below it risk is a cost, and J in Algorithm 1)
  double unobserved_risk = 0.1;     ///< risk assumed where the terrain sensor has not looked
  bool unknown_passable = false;    ///< may paths cross unknown cells?
  double unknown_cost = 3.0;        ///< their multiplier if so
};

/// A window of the robot map with a traversal cost per cell (infinite: blocked).
class CostGrid {
 public:
  CostGrid() = default;
  /// Cells of `map` within [lo, hi] (clipped to the map). Clearances are exact below
  /// `clearance_read_m` and reported as at least that beyond it (the distance transform stops
  /// there); the default computes them all exactly. The planner passes what its readers need
  /// (ClearanceReadUpTo in planner_config.h), so nothing it decides depends on the bound.
  CostGrid(const RobotMap& map, const sim::TerrainBelief& terrain, const sim::TerrainSensorParams& sensor,
           const CostParams& params, sim::Vec2 lo, sim::Vec2 hi, double clearance_read_m = 0.0);

  const sim::GridSpec& grid() const { return grid_; }  // the window, same resolution as the map
  std::size_t Bytes() const {
    return sizeof(*this) + (cost_.capacity() + risk_.capacity() + clearance_m_.capacity() + padded_.capacity()) * sizeof(float) +
           moves_.capacity();
  }
  float Cost(int ix, int iy) const { return cost_[grid_.Index(ix, iy)]; }
  bool Blocked(int ix, int iy) const { return !grid_.Contains(ix, iy) || !std::isfinite(Cost(ix, iy)); }
  bool BlockedAt(sim::Vec2 p) const { return Blocked(grid_.CellX(p.x), grid_.CellY(p.y)); }
  float Risk(int ix, int iy) const { return risk_[grid_.Index(ix, iy)]; }
  float RiskAt(sim::Vec2 p) const;
  float ClearanceAt(sim::Vec2 p) const;  ///< metres to the nearest occupied cell centre (up to the bound above)
  float Clearance(int ix, int iy) const { return clearance_m_[grid_.Index(ix, iy)]; }  // of a cell in the window
  /// Blocks every cell whose centre lies within radius_m of one of the places (found
  /// impassable, until a time: the second of each pair is not used here); the search tables are
  /// rebuilt once.
  void Block(const std::vector<std::pair<sim::Vec2, double>>& places, double radius_m);

  /// A copy holding the window and its clearances alone: what x_kino reads while the robot
  /// tracks a plan between cycles, a quarter of the whole grid's bytes. Its costs, risks and
  /// search tables are empty: only grid(), Clearance and ClearanceAt may be asked of it.
  CostGrid ClearanceField() const {
    CostGrid c;
    c.grid_ = grid_;
    c.clearance_m_ = clearance_m_;
    return c;
  }

  /// For the searches (Dijkstra, A*): the costs with a blocked border one cell wide, at padded
  /// index (x + 1) + (y + 1) * (nx + 2), so that neighbours need no bounds check; and per padded
  /// cell its allowed moves as bits k of the searches' 8 directions (into a cell not blocked,
  /// diagonally only when neither cell beside the move is blocked).
  const std::vector<float>& padded_costs() const { return padded_; }
  const std::vector<std::uint8_t>& moves() const { return moves_; }

 private:
  void MakeSearchTables();

  sim::GridSpec grid_;
  std::vector<float> cost_;
  std::vector<float> risk_;
  std::vector<float> clearance_m_;
  std::vector<float> padded_;
  std::vector<std::uint8_t> moves_;
};

/// J along a path through the cost grid: the sum over its segments of rho = risk x length, the
/// risk sampled every half cell (Section IV-C).
double PathRisk(const CostGrid& costs, const std::vector<sim::Vec2>& path);

struct AstarResult {
  std::vector<sim::Vec2> path;  ///< from start to goal, cell centres between the exact endpoints
  double cost = 0.0;
  int expansions = 0;
};

/// Dijkstra from `start` over the same graph as A*: the cost (and the path length) to every cell
/// of the window; infinity where unreachable.
struct GridDistances {
  std::vector<double> cost, length;
  std::vector<std::int32_t> parent;  ///< the previous cell on the cheapest path (-1: start or unreached)
  /// True when the cell holding p is in the window and reachable.
  bool Reachable(const sim::GridSpec& g, sim::Vec2 p) const;
};
GridDistances Dijkstra(const CostGrid& costs, sim::Vec2 start);
/// The cheapest grid path from Dijkstra's start to p as cell centres, every `spacing_m` or so
/// (the start and p excluded); empty when p is unreachable.
std::vector<sim::Vec2> GridPath(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double spacing_m);
/// p itself when reachable, else the reachable cell centre nearest p within tolerance_m.
std::optional<sim::Vec2> ReachableNear(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double tolerance_m);
/// The cell index of ReachableNear's answer, -1 when there is none.
std::int64_t ReachableCellNear(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double tolerance_m);

/// 8-connected A* with the octile heuristic (admissible: every multiplier is at least 1), no
/// corner cutting past blocked cells. A blocked start is allowed (the robot may stand inside
/// an inflated margin); a blocked goal is not. Returns nothing when no path exists.
std::optional<AstarResult> Astar(const CostGrid& costs, sim::Vec2 start, sim::Vec2 goal);

}  // namespace mldm::planner
