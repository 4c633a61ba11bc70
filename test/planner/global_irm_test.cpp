#include "planner/global_irm.h"

#include <gtest/gtest.h>

namespace mldm::planner {
namespace {

struct Fixture {
  RobotMap map{{0, 0}, {60, 20}, MapParams{}};
  sim::TerrainBelief terrain{sim::GridSpec::Covering({0, 0}, {60, 20}, 0.5)};
  sim::TerrainSensorParams sensor;
  GlobalIrmParams params;
  GlobalIrm irm;
  Fixture() {
    // A known free corridor y in [5, 15] from x = 0 to 40; unknown beyond.
    const auto& g = map.grid();
    for (int y = g.CellY(5.0); y < g.CellY(15.0); ++y)
      for (int x = 0; x < g.CellX(40.0); ++x) map.Set(x, y, CellState::kFree);
  }
  void Visit(sim::Vec2 robot, const std::vector<Frontier>& frontiers = {}) {
    irm.Apply(irm.ComputeUpdates(map, terrain, sensor, robot, frontiers, params));
  }
  static Frontier At(sim::Vec2 p, double gain) {
    Frontier f;
    f.goal = f.centroid = p;
    f.unknown_m2 = gain;
    f.cells = 8;
    return f;
  }
};

TEST(GlobalIrm, BreadcrumbsAlongThePathAreLinked) {
  Fixture f;
  for (double x = 2; x <= 30; x += 0.5) f.Visit({x, 10});
  int crumbs = 0;
  for (const auto& n : f.irm.nodes()) crumbs += n.kind == NodeKind::kBreadcrumb;
  EXPECT_GE(crumbs, 9);
  EXPECT_LE(crumbs, 11);  // one per 3 m of 28 m travelled, plus the first
  const auto paths = f.irm.ShortestPaths(f.map, {30, 10}, 0.0, f.params);
  EXPECT_NEAR(paths.length[0], 28.0, 0.6);  // back to the first breadcrumb along the chain
}

TEST(GlobalIrm, FrontiersAreMatchedUpdatedAndRemoved) {
  Fixture f;
  f.Visit({35, 10}, {Fixture::At({39.75, 10}, 20.0)});
  ASSERT_EQ(f.irm.alive_frontiers(), 1u);
  f.Visit({35, 10}, {Fixture::At({39.75, 10.5}, 12.0)});  // the same frontier, moved a little
  ASSERT_EQ(f.irm.alive_frontiers(), 1u);
  for (const auto& n : f.irm.nodes()) {
    if (n.alive && n.kind == NodeKind::kFrontier) {
      EXPECT_DOUBLE_EQ(n.gain_m2, 12.0);
    }
  }
  f.Visit({35, 10}, {});
  EXPECT_EQ(f.irm.alive_frontiers(), 0u);
}

TEST(GlobalIrm, ShortestPathReachesAFrontierThroughBreadcrumbs) {
  Fixture f;
  for (double x = 2; x <= 36; x += 1.0) f.Visit({x, 10});
  f.Visit({36, 10}, {Fixture::At({39.75, 10}, 20.0)});
  int frontier = -1;
  for (const auto& n : f.irm.nodes())
    if (n.alive && n.kind == NodeKind::kFrontier) frontier = n.id;
  ASSERT_GE(frontier, 0);
  const auto paths = f.irm.ShortestPaths(f.map, {3, 10}, 0.0, f.params);
  ASSERT_TRUE(std::isfinite(paths.cost[frontier]));
  EXPECT_NEAR(paths.length[frontier], 36.75, 1.0);
  const auto path = f.irm.PathTo(paths, {3, 10}, frontier);
  EXPECT_EQ(path.front().x, 3.0);
  EXPECT_EQ(path.back().x, 39.75);
  EXPECT_GT(path.size(), 5u);
}

TEST(GlobalIrm, AWallOnAnEdgeRemovesIt) {
  Fixture f;
  for (double x = 2; x <= 12; x += 1.0) f.Visit({x, 10});
  const auto before = f.irm.ShortestPaths(f.map, {12, 10}, 0.0, f.params);
  ASSERT_TRUE(std::isfinite(before.cost[0]));
  // A wall across the corridor at x = 6.6 (between breadcrumbs), as when a fence is detected.
  const auto& g = f.map.grid();
  for (double y = 5; y < 15; y += 0.5) f.map.Set(g.CellX(6.6), g.CellY(y), CellState::kOccupied);
  f.Visit({12, 10});
  const auto after = f.irm.ShortestPaths(f.map, {12, 10}, 0.0, f.params);
  EXPECT_FALSE(std::isfinite(after.cost[0]));
}

TEST(GlobalIrm, DroppedUpdatesLeaveAConsistentGraph) {
  Fixture f;
  f.Visit({2, 10});
  auto updates = f.irm.ComputeUpdates(f.map, f.terrain, f.sensor, {6, 10}, {}, f.params);
  ASSERT_FALSE(updates.empty());
  updates.erase(updates.begin());  // the new breadcrumb's AddNode is lost; its edges must be ignored
  f.irm.Apply(updates);
  EXPECT_EQ(f.irm.nodes().size(), 1u);
  EXPECT_TRUE(f.irm.edges().empty());
  f.Visit({6, 10});  // the next cycle adds it again
  EXPECT_EQ(f.irm.nodes().size(), 2u);
  EXPECT_EQ(f.irm.edges().size(), 1u);
}

}  // namespace
}  // namespace mldm::planner
