#include "planner/robot_map.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/episode.h"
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

}  // namespace
}  // namespace mldm::planner
