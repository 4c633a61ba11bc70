#include "planner/controller.h"

#include <gtest/gtest.h>

#include "planner/episode_runner.h"
#include "../sim/test_worlds.h"

namespace mldm::planner {
namespace {

TEST(Wander, CoversAnOpenRoomWithoutCollisions) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  WanderController c(1, w->params().robot);
  const auto run = RunEpisode(*w, c, 1, 300.0, false);
  EXPECT_TRUE(run.final_state.events.empty());
  EXPECT_GT(run.final_state.coverage.CoveredM2(), 0.9 * w->FreeAreaM2());
}

TEST(Wander, DrivesAndCoversInTheMaze) {
  const sim::World w(sim::LoadScenario("maze"), sim::SimParams{});
  WanderController c(2, w.params().robot);
  const auto run = RunEpisode(w, c, 2, 300.0, false);
  EXPECT_GT(run.final_state.distance_m, 100.0);
  EXPECT_GT(run.final_state.coverage.CoveredM2(), 300.0);
}

TEST(Waypoints, ReachesEachInTurnAndStops) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  WaypointController c({{20, 15}, {20, 20}, {10, 20}}, w->params().robot);
  const auto run = RunEpisode(*w, c, 1, 60.0, false);
  EXPECT_EQ(c.next_index(), 3u);
  EXPECT_LT(sim::Norm(run.final_state.robot.pose.position() - sim::Vec2{10, 20}), 0.6);
  EXPECT_NEAR(run.final_state.robot.v_mps, 0.0, 1e-9);
}

TEST(FreeDistance, CorridorCheck) {
  // A wall 3 m ahead, across the whole view.
  std::vector<float> scan(360);
  for (int i = 0; i < 360; ++i) {
    const double a = sim::World::BeamAngle(i, 360);
    scan[i] = std::cos(a) > 0.05 ? static_cast<float>(std::min(3.0 / std::cos(a), 20.0)) : 20.0f;
  }
  const auto pts = ScanPoints(scan);
  EXPECT_NEAR(FreeDistanceAlong(pts, 0.0, 0.6, 8.0), 3.0, 0.01);
  EXPECT_NEAR(FreeDistanceAlong(pts, std::numbers::pi / 2, 0.6, 8.0), 8.0, 1e-12);
}

}  // namespace
}  // namespace mldm::planner
