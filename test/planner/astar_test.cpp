#include "planner/astar.h"

#include <cmath>
#include <limits>
#include <queue>

#include <gtest/gtest.h>

#include "sim/rng.h"

namespace mldm::planner {
namespace {

// A 20 m x 10 m map, all free, with no terrain observed.
struct Fixture {
  RobotMap map{{0, 0}, {20, 10}, MapParams{}};
  sim::TerrainBelief terrain{sim::GridSpec::Covering({0, 0}, {20, 10}, 0.5)};
  sim::TerrainSensorParams sensor;
  CostParams params;
  Fixture() {
    const auto& g = map.grid();
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) map.Set(x, y, CellState::kFree);
  }
  void Wall(double x, double y0, double y1) {
    for (double y = y0; y <= y1; y += 0.25) map.Set(map.grid().CellX(x), map.grid().CellY(y), CellState::kOccupied);
  }
  CostGrid Costs() const { return CostGrid(map, terrain, sensor, params, {0, 0}, {20, 10}); }
};

double Length(const std::vector<sim::Vec2>& path) {
  double l = 0;
  for (std::size_t i = 1; i < path.size(); ++i) l += sim::Norm(path[i] - path[i - 1]);
  return l;
}

TEST(Astar, StraightLineInFreeSpace) {
  Fixture f;
  f.params.unobserved_risk = 0.0;
  const auto r = Astar(f.Costs(), {2.25, 5.25}, {17.25, 5.25});
  ASSERT_TRUE(r);
  EXPECT_NEAR(Length(r->path), 15.0, 1e-9);
  EXPECT_NEAR(r->cost, 15.0, 1e-6);
}

TEST(Astar, GoesThroughTheGapAndKeepsClearance) {
  Fixture f;
  f.Wall(10.25, 0.0, 6.0);  // a wall from the floor up to y = 6 m, gap above
  const CostGrid costs = f.Costs();
  const auto r = Astar(costs, {5.25, 2.25}, {15.25, 2.25});
  ASSERT_TRUE(r);
  bool through_gap = false;
  for (const auto& p : r->path) {
    EXPECT_GE(costs.ClearanceAt(p), f.params.hard_clearance_m - 1e-6);
    through_gap = through_gap || (std::fabs(p.x - 10.25) < 0.3 && p.y > 6.0);
  }
  EXPECT_TRUE(through_gap);
  // Up over the wall's end (6 m, plus the clearance) and down again.
  EXPECT_GT(Length(r->path), 2 * std::hypot(5.0, 6.0 + f.params.hard_clearance_m - 2.25));
}

TEST(Astar, NoPathWhenWalledOff) {
  Fixture f;
  f.Wall(10.25, 0.0, 10.0);
  EXPECT_FALSE(Astar(f.Costs(), {5.25, 5.25}, {15.25, 5.25}));
  // Unknown space is not crossed unless allowed.
  Fixture u;
  for (double y = 0; y < 10; y += 0.5)
    for (double x = 9.0; x < 11.0; x += 0.5) u.map.Set(u.map.grid().CellX(x), u.map.grid().CellY(y), CellState::kUnknown);
  EXPECT_FALSE(Astar(u.Costs(), {5.25, 5.25}, {15.25, 5.25}));
  u.params.unknown_passable = true;
  EXPECT_TRUE(Astar(u.Costs(), {5.25, 5.25}, {15.25, 5.25}));
}

TEST(Astar, AvoidsRiskWhenADetourIsCheaper) {
  Fixture f;
  f.params.unobserved_risk = 0.0;
  // A band of moderately risky ground (slope 0.25 rad, risk about 0.42) across the middle,
  // observed by the terrain sensor, with a safe way round at the top.
  const auto& tg = f.terrain.grid();
  for (int y = tg.CellY(0.1); y <= tg.CellY(7.9); ++y)
    for (int x = tg.CellX(8.1); x <= tg.CellX(11.9); ++x) f.terrain.Fuse(x, y, {0.25, 0, 0}, 100.0);
  for (int y = tg.CellY(8.1); y <= tg.CellY(9.9); ++y)
    for (int x = tg.CellX(8.1); x <= tg.CellX(11.9); ++x) f.terrain.Fuse(x, y, {0, 0, 0}, 100.0);
  const auto safe = Astar(f.Costs(), {2.25, 4.25}, {17.25, 4.25});
  ASSERT_TRUE(safe);
  double max_risk = 0;
  const CostGrid costs = f.Costs();
  for (const auto& p : safe->path) max_risk = std::max<double>(max_risk, costs.RiskAt(p));
  EXPECT_LT(max_risk, 0.1) << "the path should go round the risky band";
  f.params.risk_weight = 0.0;
  const auto direct = Astar(f.Costs(), {2.25, 4.25}, {17.25, 4.25});
  ASSERT_TRUE(direct);
  EXPECT_NEAR(Length(direct->path), 15.0, 1e-9);
}

// Dijkstra on the same graph: A*'s costs must equal it (the heuristic is admissible).
double Dijkstra(const CostGrid& c, sim::Vec2 start, sim::Vec2 goal) {
  const auto& g = c.grid();
  std::vector<double> d(g.size(), std::numeric_limits<double>::infinity());
  using E = std::pair<double, std::size_t>;
  std::priority_queue<E, std::vector<E>, std::greater<>> q;
  const std::size_t s = g.Index(g.CellX(start.x), g.CellY(start.y));
  d[s] = 0;
  q.push({0, s});
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!q.empty()) {
    auto [dist, i] = q.top();
    q.pop();
    if (dist > d[i]) continue;
    const int x = static_cast<int>(i % g.nx), y = static_cast<int>(i / g.nx);
    for (int k = 0; k < 8; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (c.Blocked(nx, ny)) continue;
      if (k >= 4 && (c.Blocked(x + dx[k], y) || c.Blocked(x, y + dy[k]))) continue;
      const double step = g.resolution_m * (k >= 4 ? std::sqrt(2.0) : 1.0);
      const double own = c.Blocked(x, y) ? c.Cost(nx, ny) : c.Cost(x, y);
      const double nd = dist + step * 0.5 * (c.Cost(nx, ny) + own);
      const std::size_t j = g.Index(nx, ny);
      if (nd < d[j]) {
        d[j] = nd;
        q.push({nd, j});
      }
    }
  }
  return d[g.Index(g.CellX(goal.x), g.CellY(goal.y))];
}

TEST(Astar, OptimalOnRandomMaps) {
  sim::Rng rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    Fixture f;
    for (int k = 0; k < 25; ++k) {
      const double x = rng.Uniform(3, 17), y = rng.Uniform(0, 10);
      f.map.Set(f.map.grid().CellX(x), f.map.grid().CellY(y), CellState::kOccupied);
    }
    const auto& tg = f.terrain.grid();
    for (int k = 0; k < 60; ++k)
      f.terrain.Fuse(static_cast<int>(rng.Below(tg.nx)), static_cast<int>(rng.Below(tg.ny)), {rng.Uniform(0, 0.3), 0, 0}, 50.0);
    const CostGrid costs = f.Costs();
    const sim::Vec2 a{1.25, rng.Uniform(1, 9)}, b{18.75, rng.Uniform(1, 9)};
    if (costs.BlockedAt(b)) continue;
    const auto r = Astar(costs, a, b);
    const double ref = Dijkstra(costs, a, b);
    if (!std::isfinite(ref)) {
      EXPECT_FALSE(r);
      continue;
    }
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->cost, ref, 1e-6 * ref);
  }
}

}  // namespace
}  // namespace mldm::planner
