#include "planner/robot_map.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "planner/controller.h"
#include "sim/episode.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "../sim/test_worlds.h"

namespace mldm::planner {
namespace {

constexpr const char* kRoomWithWall = R"({"format": "mldm-ast/scenario@1",
  "bounds": {"min": [0, 0], "max": [30, 30]}, "start": {"x": 10, "y": 15},
  "walls": [{"chain": [[15, 10], [15, 20]]}]})";

// A wall on a cell boundary lands in the cell on either side, as rounding has it.
bool OccupiedNear(const RobotMap& map, sim::Vec2 p) {
  for (double dx : {-0.3, 0.0, 0.3})
    for (double dy : {-0.3, 0.0, 0.3})
      if (map.StateAt(p + sim::Vec2{dx, dy}) == CellState::kOccupied) return true;
  return false;
}

TEST(RobotMap, ScanMarksFreeOccupiedAndLeavesShadowsUnknown) {
  const auto w = test::MakeWorld(kRoomWithWall);
  RobotMap map(w->scenario().bounds_min - sim::Vec2{1, 1}, w->scenario().bounds_max + sim::Vec2{1, 1}, MapParams{});
  std::vector<float> scan(360);
  const sim::Pose2 pose = w->scenario().start;
  w->Scan(pose, 20.0, scan);
  map.Integrate(pose, scan, 20.0);
  EXPECT_EQ(map.StateAt({12, 15}), CellState::kFree);
  EXPECT_EQ(map.StateAt({15.1, 15}), CellState::kOccupied);
  EXPECT_EQ(map.StateAt({14.9, 15}), CellState::kOccupied);  // the wall lies on the cell boundary
  EXPECT_EQ(map.StateAt({20, 15}), CellState::kUnknown);      // in the wall's shadow
  EXPECT_TRUE(OccupiedNear(map, {0.0, 15}));                  // bounds wall at 10 m
  EXPECT_EQ(map.StateAt({10, 28}), CellState::kUnknown);      // 13 m away: beyond the 12 m free trace
  EXPECT_TRUE(OccupiedNear(map, {10, 30.0}));                 // but the wall 15 m away is mapped
}

TEST(RobotMap, BelievedCoverageIsTheDiscInSight) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  RobotMap map(w->scenario().bounds_min - sim::Vec2{1, 1}, w->scenario().bounds_max + sim::Vec2{1, 1}, MapParams{});
  std::vector<float> scan(360);
  w->Scan(w->scenario().start, 20.0, scan);
  map.Integrate(w->scenario().start, scan, 20.0);
  const double disc = std::numbers::pi * 16.0;
  EXPECT_NEAR(static_cast<double>(map.seen_cells()) * map.grid().CellArea(), disc, 0.08 * disc);  // 0.5 m cells
}

TEST(RobotMap, RepeatedMissesClearAStaleObstacle) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  RobotMap map(w->scenario().bounds_min - sim::Vec2{1, 1}, w->scenario().bounds_max + sim::Vec2{1, 1}, MapParams{});
  const auto& g = map.grid();
  map.Set(g.CellX(18.0), g.CellY(15.0), CellState::kOccupied);
  std::vector<float> scan(360);
  w->Scan(w->scenario().start, 20.0, scan);
  for (int i = 0; i < 20; ++i) map.Integrate(w->scenario().start, scan, 20.0);
  EXPECT_EQ(map.StateAt({18.0, 15.0}), CellState::kFree);
}

TEST(RobotMap, SnapshotCopyIsIndependent) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  RobotMap map(w->scenario().bounds_min - sim::Vec2{1, 1}, w->scenario().bounds_max + sim::Vec2{1, 1}, MapParams{});
  const RobotMap before = map;
  std::vector<float> scan(360);
  w->Scan(w->scenario().start, 20.0, scan);
  map.Integrate(w->scenario().start, scan, 20.0);
  EXPECT_GT(map.known_cells(), 100u);
  EXPECT_EQ(before.known_cells(), 0u);
  EXPECT_EQ(before.StateAt({16, 15}), CellState::kUnknown);
}

struct MapDigest {
  std::size_t known = 0, seen = 0;
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over every cell's log-odds and coverage
};

MapDigest WanderAndDigest(const char* scenario, std::uint64_t seed, double seconds) {
  const sim::World world(sim::LoadScenario(scenario), sim::SimParams{});
  const auto& sc = world.scenario();
  RobotMap map(sc.bounds_min - sim::Vec2{2, 2}, sc.bounds_max + sim::Vec2{2, 2}, MapParams{});
  WanderController driver(seed, world.params().robot);
  sim::EpisodeState state = sim::Reset(world, seed);
  bool scanned = true;
  while (state.time_s(world) < seconds) {
    if (scanned) map.Integrate(state.estimated_pose, state.scan, world.params().lidar.range_m);
    scanned = sim::Step(world, state, driver.Command(world, state, scanned)).scanned;
  }
  MapDigest d{map.known_cells(), map.seen_cells()};
  const auto& g = map.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      d.hash = (d.hash ^ static_cast<std::uint8_t>(map.LogOdds(x, y))) * 1099511628211ull;
      d.hash = (d.hash ^ static_cast<std::uint8_t>(map.Seen(x, y))) * 1099511628211ull;
    }
  return d;
}

TEST(RobotMap, AnEpisodesMapIsExactlyAsRecorded) {
  // Every cell's log-odds and believed coverage after 5 minutes of wandering (measured scans,
  // estimated poses, latching), as digests recorded when the map integration last changed on
  // purpose: speed work must leave them bit for bit the same.
  const MapDigest maze = WanderAndDigest("maze", 2, 300.0);
  EXPECT_EQ(maze.known, 4362u);
  EXPECT_EQ(maze.seen, 2895u);
  EXPECT_EQ(maze.hash, 2620292146322985890ull);
  const MapDigest cave = WanderAndDigest("cave", 2, 300.0);
  EXPECT_EQ(cave.known, 4569u);
  EXPECT_EQ(cave.seen, 3181u);
  EXPECT_EQ(cave.hash, 15142461604655664310ull);
}

}  // namespace
}  // namespace mldm::planner
