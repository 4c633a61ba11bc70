#include "sim/coverage.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "planner/controller.h"
#include "planner/episode_runner.h"
#include "sim/episode.h"
#include "test_worlds.h"

namespace mldm::sim {
namespace {

TEST(Coverage, DiscInOpenRoomMatchesAnalyticArea) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  const EpisodeState s = Reset(*w, 1);
  const double disc = std::numbers::pi * 4.0 * 4.0;
  EXPECT_NEAR(s.coverage.CoveredM2(), disc, 0.02 * disc);
}

TEST(Coverage, KnownRoomIsCoveredToItsArea) {
  // Drive a loop that passes within 4 m of every point of a 10 m x 8 m room.
  const auto w = test::MakeWorld(test::kSmallRoom);
  planner::WaypointController drive({{2.5, 2.5}, {7.5, 2.5}, {7.5, 5.5}, {2.5, 5.5}, {2.5, 2.5}}, w->params().robot);
  const auto run = planner::RunEpisode(*w, drive, 3, 60.0, false);
  EXPECT_TRUE(run.final_state.events.empty());
  EXPECT_NEAR(run.final_state.coverage.CoveredM2(), 80.0, 0.02 * 80.0);
  EXPECT_LE(run.final_state.coverage.CoveredM2(), w->FreeAreaM2());
}

TEST(Coverage, WallsBlockSightFencesDoNot) {
  const char* walled = R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 30]},
      "start": {"x": 15, "y": 15}, "walls": [{"chain": [[17, 0], [17, 30]]}]})";
  const char* fenced = R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 30]},
      "start": {"x": 15, "y": 15}, "fences": [{"chain": [[17, 0], [17, 30]]}]})";
  const auto ww = test::MakeWorld(walled), wf = test::MakeWorld(fenced);
  const EpisodeState sw = Reset(*ww, 1), sf = Reset(*wf, 1);
  const GridSpec& g = ww->coverage_grid();
  int behind_wall = 0, behind_fence = 0;
  for (int y = 0; y < g.ny; ++y)
    for (int x = g.CellX(17.2); x < g.nx; ++x) {
      behind_wall += sw.coverage.Covered(x, y);
      behind_fence += sf.coverage.Covered(x, y);
    }
  EXPECT_EQ(behind_wall, 0);
  EXPECT_GT(behind_fence, 100);
  // Left of the wall: a disc cut by the chord at 2 m from the centre.
  const double r = 4.0, d = 2.0;
  const double segment = r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d);
  const double visible = std::numbers::pi * r * r - segment;
  EXPECT_NEAR(sw.coverage.CoveredM2(), visible, 0.02 * visible);
}

TEST(Coverage, SnapshotsShareTilesUntilWritten) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  EpisodeState s = Reset(*w, 1);
  const EpisodeState snapshot = s;
  const std::size_t before = snapshot.coverage.covered_cells();
  planner::WaypointController drive({{25, 15}}, w->params().robot);
  for (int i = 0; i < 200; ++i) Step(*w, s, drive.Command(*w, s, true));
  EXPECT_GT(s.coverage.covered_cells(), before);
  EXPECT_EQ(snapshot.coverage.covered_cells(), before);
  // The snapshot's cells were not changed through shared tiles.
  const EpisodeState fresh = Reset(*w, 1);
  EXPECT_TRUE(snapshot.coverage.cells().ContentEquals(fresh.coverage.cells()));
}

}  // namespace
}  // namespace mldm::sim
