#include "planner/frontier.h"

#include <gtest/gtest.h>

namespace mldm::planner {
namespace {

TEST(Frontier, KnownRoomWithAnOpeningHasOneFrontierThere) {
  // A known 10 m x 10 m square of free cells inside an unknown map, walled except for a
  // 2 m opening on the east side.
  RobotMap map({0, 0}, {30, 30}, MapParams{});
  const auto& g = map.grid();
  for (int y = g.CellY(10); y < g.CellY(20); ++y)
    for (int x = g.CellX(10); x < g.CellX(20); ++x) {
      const bool border = x == g.CellX(10) || x == g.CellX(20) - 1 || y == g.CellY(10) || y == g.CellY(20) - 1;
      const bool opening = x == g.CellX(20) - 1 && y >= g.CellY(14) && y < g.CellY(16);
      map.Set(x, y, border && !opening ? CellState::kOccupied : CellState::kFree);
      if (!(border && !opening)) map.SetSeen(x, y);  // the room is covered
    }
  const auto fs = ExtractFrontiers(map, FrontierParams{});
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_NEAR(fs[0].goal.x, 19.75, 1e-9);
  EXPECT_NEAR(fs[0].centroid.y, 15.0, 0.01);
  EXPECT_EQ(fs[0].cells, 4);
  EXPECT_GT(fs[0].unknown_m2, 10.0);  // the unknown half-disc beyond the opening
}

TEST(Frontier, FreeButUncoveredAreaIsAFrontierToo) {
  // All known free, only a disc covered: the frontier is the disc's rim, though nothing is unknown.
  RobotMap map({0, 0}, {30, 30}, MapParams{});
  const auto& g = map.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      map.Set(x, y, CellState::kFree);
      if (sim::Norm(g.Center(x, y) - sim::Vec2{15, 15}) < 4.0) map.SetSeen(x, y);
    }
  const auto fs = ExtractFrontiers(map, FrontierParams{});
  ASSERT_FALSE(fs.empty());
  for (const auto& f : fs) {
    EXPECT_NEAR(sim::Norm(f.goal - sim::Vec2{15, 15}), 3.6, 0.5);
    EXPECT_GT(f.unknown_m2, 10.0);
  }
}

TEST(Frontier, LongFrontiersSplitAndTinyOnesAreDropped) {
  RobotMap map({0, 0}, {40, 20}, MapParams{});
  const auto& g = map.grid();
  // A free strip 30 m long: its whole rim is frontier.
  for (int y = g.CellY(9); y < g.CellY(11); ++y)
    for (int x = g.CellX(5); x < g.CellX(35); ++x) {
      map.Set(x, y, CellState::kFree);
      map.SetSeen(x, y);
    }
  map.Set(g.CellX(2), g.CellY(2), CellState::kFree);  // a single covered cell: too small
  map.SetSeen(g.CellX(2), g.CellY(2));
  FrontierParams p;
  const auto fs = ExtractFrontiers(map, p);
  EXPECT_GE(fs.size(), 5u);  // 30 m long, at most 6 m per frontier
  for (const auto& f : fs) EXPECT_GE(f.cells, p.min_cells);
  // Restricted to a box, only its frontiers come back.
  const auto local = ExtractFrontiers(map, p, {5, 0}, {12, 20});
  EXPECT_LT(local.size(), fs.size());
  for (const auto& f : local) EXPECT_LE(f.goal.x, 12.0);
}

}  // namespace
}  // namespace mldm::planner
