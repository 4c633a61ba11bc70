#include "planner/frontier.h"

#include <gtest/gtest.h>

#include "planner/controller.h"
#include "sim/episode.h"
#include "sim/scenario.h"
#include "sim/world.h"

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

std::size_t compared = 0;  // frontiers compared by the test running (it resets this)
void ExpectSameFrontiers(const std::vector<Frontier>& a, const std::vector<Frontier>& b) {
  ASSERT_EQ(a.size(), b.size());
  compared += a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].goal, b[i].goal) << i;
    EXPECT_EQ(a[i].centroid, b[i].centroid) << i;
    EXPECT_EQ(a[i].cells, b[i].cells) << i;
    EXPECT_EQ(a[i].unknown_m2, b[i].unknown_m2) << i;
  }
}

TEST(Frontier, TheCacheGivesExactlyWhatAFullExtractionGives) {
  // A robot wandering the maze builds its map scan by scan; every few scans the cache's
  // frontiers (both sources) must be those of a full extraction, bit for bit, also for a copy
  // of the cache and for a map that diverged from the one the cache last saw.
  compared = 0;
  const sim::World world(sim::LoadScenario("maze"), sim::SimParams{});
  const auto& sc = world.scenario();
  RobotMap map(sc.bounds_min - sim::Vec2{2, 2}, sc.bounds_max + sim::Vec2{2, 2}, MapParams{});
  WanderController driver(3, world.params().robot);
  sim::EpisodeState state = sim::Reset(world, 3);
  FrontierCache cache;
  FrontierParams coverage, mapped;
  mapped.source = "map";
  RobotMap fork;
  int scans = 0;
  bool scanned = true;
  while (state.time_s(world) < 150.0) {
    if (scanned) {
      map.Integrate(state.estimated_pose, state.scan, world.params().lidar.range_m);
      if (++scans % 4 == 0) {
        ExpectSameFrontiers(cache.Extract(map, coverage), ExtractFrontiers(map, coverage));
        if (scans % 12 == 0) ExpectSameFrontiers(cache.Extract(map, mapped), ExtractFrontiers(map, mapped));
      }
      if (scans == 200) fork = map;
    }
    scanned = sim::Step(world, state, driver.Command(world, state, scanned)).scanned;
  }
  FrontierCache copy = cache;
  ExpectSameFrontiers(copy.Extract(map, coverage), ExtractFrontiers(map, coverage));
  // The fork stopped changing 100 s ago, and the cache has seen only the original since.
  ExpectSameFrontiers(cache.Extract(fork, coverage), ExtractFrontiers(fork, coverage));
  const auto& g = fork.grid();
  for (int x = g.nx / 3; x < g.nx / 2; ++x) fork.SetSeen(x, g.ny / 2);
  ExpectSameFrontiers(cache.Extract(fork, coverage), ExtractFrontiers(fork, coverage));
  ExpectSameFrontiers(copy.Extract(map, coverage), ExtractFrontiers(map, coverage));
  EXPECT_GT(compared, 1000u);  // the comparisons were of something
}

TEST(Frontier, TheCacheSeesChangesAcrossRegionBorders) {
  // A covered strip ends at a region border; covering the next column, which lies in the next
  // region, moves the frontier cells across the border and changes gains on both sides.
  RobotMap map({0, 0}, {32, 32}, MapParams{});
  const auto& g = map.grid();
  const int edge = RobotMap::kRegion;  // the first column of the second region
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      map.Set(x, y, CellState::kFree);
      if (x < edge && y > 10 && y < 30) map.SetSeen(x, y);
    }
  FrontierCache cache;
  const FrontierParams p;
  ExpectSameFrontiers(cache.Extract(map, p), ExtractFrontiers(map, p));
  for (int y = 11; y < 30; ++y) map.SetSeen(edge, y);
  const auto fs = cache.Extract(map, p);
  ExpectSameFrontiers(fs, ExtractFrontiers(map, p));
  for (const auto& f : fs) EXPECT_NE(g.CellX(f.goal.x), edge - 1);
  map.Set(edge + 2, 20, CellState::kOccupied);  // a wall cell within reach of a frontier's view
  ExpectSameFrontiers(cache.Extract(map, p), ExtractFrontiers(map, p));
}

}  // namespace
}  // namespace mldm::planner
