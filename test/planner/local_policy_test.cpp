#include "planner/local_policy.h"

#include <gtest/gtest.h>

namespace mldm::planner {
namespace {

// A 40 m x 40 m map, all known free; everything covered except where `uncovered` says.
struct World {
  RobotMap map{{0, 0}, {40, 40}, MapParams{}};
  sim::TerrainBelief terrain{sim::GridSpec::Covering({0, 0}, {40, 40}, 0.5)};
  CostParams cost_params;
  template <typename F>
  explicit World(F uncovered) {
    cost_params.unobserved_risk = 0.0;
    const auto& g = map.grid();
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        map.Set(x, y, CellState::kFree);
        if (!uncovered(g.Center(x, y))) map.SetSeen(x, y);
      }
  }
  LocalPolicy Solve(sim::Vec2 robot, const LocalPolicyParams& p = {}) const {
    const CostGrid costs(map, terrain, sim::TerrainSensorParams{}, cost_params, {0, 0}, {40, 40});
    const LocalIrm irm(map, costs, robot, LocalIrmParams{});
    return SolveLocalPolicy(irm, robot, p);
  }
};

TEST(LocalPolicy, HeadsForTheUncoveredArea) {
  const World w([](sim::Vec2 c) { return c.x > 26 && c.x < 32 && c.y > 18 && c.y < 22; });
  const LocalPolicy pol = w.Solve({20.2, 20.2});
  ASSERT_TRUE(pol.found);
  EXPECT_GT(pol.path.back().x, 24.0);
  EXPECT_GT(pol.utility, 5.0);
  EXPECT_LE(pol.path.size(), 13u);  // the start and at most T^l = 12 steps
}

TEST(LocalPolicy, NothingToCoverMeansNoPolicy) {
  const World w([](sim::Vec2) { return false; });
  const LocalPolicy pol = w.Solve({20.2, 20.2});
  EXPECT_FALSE(pol.found);
  EXPECT_DOUBLE_EQ(pol.utility, 0.0);
}

TEST(LocalPolicy, DiscountFavoursNearerReward) {
  // Equal uncovered patches 5 m west and 9 m east: the nearer one wins.
  const World w([](sim::Vec2 c) {
    return (c.y > 18 && c.y < 22) && ((c.x > 13 && c.x < 16) || (c.x > 29 && c.x < 32));
  });
  const LocalPolicy pol = w.Solve({20.2, 20.2});
  ASSERT_TRUE(pol.found);
  // It goes west first (and may head east afterwards, toward the other patch).
  ASSERT_GE(pol.path.size(), 5u);
  EXPECT_LT(pol.path[4].x, pol.path[0].x - 3.0);
}

TEST(LocalPolicy, AvoidsBlockedCellsAndAccumulatesRisk) {
  World w([](sim::Vec2 c) { return c.x > 26 && c.x < 32 && c.y > 18 && c.y < 22; });
  // A wall across the way east with a gap far south, and risky ground on the direct line.
  const auto& g = w.map.grid();
  for (double y = 15.0; y < 40; y += 0.5) w.map.Set(g.CellX(23.0), g.CellY(y), CellState::kOccupied);
  const LocalPolicy pol = w.Solve({20.2, 20.2});
  const CostGrid costs(w.map, w.terrain, sim::TerrainSensorParams{}, w.cost_params, {0, 0}, {40, 40});
  for (const auto& p : pol.path) EXPECT_FALSE(costs.BlockedAt(p));
  EXPECT_GE(pol.risk, 0.0);
  // With risky ground everywhere observed, J grows with path length.
  World risky([](sim::Vec2 c) { return c.x > 26 && c.x < 32 && c.y > 18 && c.y < 22; });
  const auto& tg = risky.terrain.grid();
  for (int y = 0; y < tg.ny; ++y)
    for (int x = 0; x < tg.nx; ++x) risky.terrain.Fuse(x, y, {0.15, 0, 0}, 100.0);
  const LocalPolicy rp = risky.Solve({20.2, 20.2});
  ASSERT_TRUE(rp.found);
  EXPECT_GT(rp.risk, 0.2 * (static_cast<double>(rp.path.size()) - 1));
}

}  // namespace
}  // namespace mldm::planner
