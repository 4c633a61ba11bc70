// Whole episodes with the planner: determinism, the episode log's coverage replay, and that
// no planner freezes in the maze (the stalls fixed in docs/dev/README.md).
#include <gtest/gtest.h>

#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "sim/scenario.h"

namespace mldm::planner {
namespace {

TEST(Episode, AWholeMldmEpisodeIsDeterministic) {
  const sim::World world(sim::LoadScenario("maze"), sim::SimParams{});
  PlannerConfig config;
  auto run = [&] {
    Planner p(config, world, 11);
    EpisodeRun r = RunEpisode(world, p, 11, 90.0, true);
    return std::make_pair(sim::Fingerprint(r.final_state), r.log.extra.size());
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  // A copy taken mid-episode continues exactly as the original.
  Planner p(config, world, 11);
  sim::EpisodeState s = sim::Reset(world, 11);
  bool scanned = true;
  while (s.time_s(world) < 30.0) scanned = sim::Step(world, s, p.Command(world, s, scanned)).scanned;
  Planner q = p;
  sim::EpisodeState t = s;
  bool scanned_t = scanned;
  for (int i = 0; i < 400; ++i) {
    scanned = sim::Step(world, s, p.Command(world, s, scanned)).scanned;
    scanned_t = sim::Step(world, t, q.Command(world, t, scanned_t)).scanned;
  }
  EXPECT_EQ(sim::Fingerprint(s), sim::Fingerprint(t));
}

TEST(Episode, CoverageReplayedFromTheLogEqualsTheEpisodes) {
  const sim::World world(sim::LoadScenario("subway"), sim::SimParams{});
  Planner p(PlannerConfig{}, world, 3);
  const EpisodeRun r = RunEpisode(world, p, 3, 60.0, true);
  const sim::CoverageMap replayed = sim::ReplayCoverage(world, r.log, 1e9);
  const sim::GridSpec& g = world.coverage_grid();
  std::size_t differ = 0;
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) differ += (replayed.Covered(x, y) ? 1 : 0) != r.log.covered[g.Index(x, y)];
  EXPECT_EQ(differ, 0u);
  // Half way, the replay's area is the sample's.
  const auto& mid = r.log.samples[r.log.samples.size() / 2];
  EXPECT_DOUBLE_EQ(sim::ReplayCoverage(world, r.log, mid.time_s).CoveredM2(), mid.covered_m2);
}

class NoFreeze : public ::testing::TestWithParam<const char*> {};

// Seeds and worlds in which earlier versions of the stack froze or paced on the spot for
// minutes (plans to the spot the robot stood on, oscillation between far frontiers, walls
// eroded by grazing beams): over 5 minutes every planner keeps driving and covering.
TEST_P(NoFreeze, KeepsDrivingAndCoveringInTheMaze) {
  const sim::World world(sim::LoadScenario("maze"), sim::SimParams{});
  for (std::uint64_t seed : {3, 4}) {
    PlannerConfig config;
    config.kind = GetParam();
    Planner p(config, world, seed);
    const EpisodeRun r = RunEpisode(world, p, seed, 300.0, false);
    EXPECT_GT(r.final_state.distance_m, 150.0) << GetParam() << " seed " << seed;
    EXPECT_GT(r.final_state.coverage.CoveredM2(), 150.0) << GetParam() << " seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryPlanner, NoFreeze, ::testing::Values("mldm", "hcp", "nbv", "hfe"));

}  // namespace
}  // namespace mldm::planner
