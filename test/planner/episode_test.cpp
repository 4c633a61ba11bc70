// Whole episodes with the planner: determinism, the episode log's coverage replay, and that
// no planner freezes in the maze (the stalls fixed in docs/dev/README.md).
#include <gtest/gtest.h>

#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "sim/scenario.h"

#include <tuple>
#include <type_traits>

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
}

static_assert(std::is_copy_constructible_v<PlannerState> && std::is_copy_assignable_v<PlannerState>,
              "the planner's state is a value: its default copy is a snapshot");
static_assert(std::is_copy_assignable_v<Planner>);

// A snapshot saved mid-episode (the planner and the simulator state, copied), run on, then
// restored (assigned back): the continuation is the same, tick for tick, for every kind.
class Snapshot : public ::testing::TestWithParam<std::string> {};

TEST_P(Snapshot, RestoredMidEpisodeContinuesBitForBit) {
  const sim::World world(sim::LoadScenario("maze"), sim::SimParams{});
  PlannerConfig config;
  config.kind = GetParam();
  Planner planner(config, world, 5);
  EpisodeCursor episode{sim::Reset(world, 5)};
  RunTicks(world, planner, episode, 40 * 20);  // 40 s
  const Planner saved_planner = planner;
  const EpisodeCursor saved_episode = episode;
  const int cycles_at_save = planner.cycles();
  // A disturbance of the graph scheduled after the snapshot must not leak into it.
  auto run_on = [&](bool disturb) {
    std::vector<std::uint64_t> prints;
    std::vector<std::string> reasons;
    for (int k = 0; k < 120; ++k) {  // 60 s in half-second pieces
      GraphDisturbanceStep hold;
      hold.hold_s = 4.0;
      if (disturb && k == 3) planner.DisturbGraph(hold, episode.state.time_s(world));
      RunTicks(world, planner, episode, episode.state.tick + 10);
      prints.push_back(sim::Fingerprint(episode.state));
      reasons.push_back(planner.last_decision().reason);
    }
    return std::make_tuple(prints, reasons, planner.cycles(), planner.switches_local_to_global(),
                           planner.global_irm().nodes().size(), planner.map().seen_cells());
  };
  const auto first = run_on(false);
  planner = saved_planner;
  episode = saved_episode;
  EXPECT_EQ(run_on(false), first);
  // Disturbed, then restored again: still the undisturbed continuation (nothing the live
  // planner did reached the snapshot through shared state).
  planner = saved_planner;
  episode = saved_episode;
  run_on(true);
  planner = saved_planner;
  episode = saved_episode;
  EXPECT_EQ(run_on(false), first);
  EXPECT_EQ(saved_episode.state.tick, 40 * 20);
  EXPECT_EQ(saved_planner.cycles(), cycles_at_save);
}

INSTANTIATE_TEST_SUITE_P(EveryPlanner, Snapshot, ::testing::ValuesIn(PlannerKindNames()));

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

class NoFreeze : public ::testing::TestWithParam<std::string> {};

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

INSTANTIATE_TEST_SUITE_P(EveryPlanner, NoFreeze, ::testing::ValuesIn(PlannerKindNames()));

}  // namespace
}  // namespace mldm::planner
