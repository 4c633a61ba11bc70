// One conformance test run against every planner (in the manner of OMPL's PlannerTest): each
// must explore a known room, never command beyond the robot's limits, and never plan x_A*
// through cells its own map knows to be occupied. Then every planner runs on every hand-made
// world of scenarios/conformance/ (fences with gaps, rooms reached the long way round, dead
// ends, a risky shortcut, narrow doors, drop-offs): no freeze, no collision, no fall, and a
// share of the free area covered.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <tuple>

#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "planner/stillness.h"
#include "sim/scenario.h"
#include "../sim/test_worlds.h"

namespace mldm::planner {
namespace {

// A 24 m x 18 m room with three obstacles and an inner wall: about 400 m2 to cover.
constexpr const char* kRoom = R"({"format": "mldm-ast/scenario@1", "name": "conformance-room",
  "bounds": {"min": [0, 0], "max": [24, 18]}, "start": {"x": 3, "y": 3, "theta": 0.5},
  "walls": [{"box": {"min": [11.8, 0], "max": [12.2, 11]}}],
  "obstacles": [{"box": {"min": [5, 9], "max": [7, 11]}}, {"circle": {"center": [18, 5], "radius": 1.2}},
                {"polygon": [[16, 12], [19, 12], [18, 15]]}]})";

// Checks every command the planner gives, then forwards it.
class Checked final : public Controller {
 public:
  explicit Checked(Planner& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  sim::VelocityCommand Command(const sim::World& w, const sim::EpisodeState& s, bool scanned) override {
    const sim::VelocityCommand c = inner_.Command(w, s, scanned);
    const auto& r = w.params().robot;
    if (std::fabs(c.v_mps) > r.max_speed_mps + 1e-9 || std::fabs(c.omega_rps) > r.max_turn_rate_rps + 1e-9) ++beyond_limits;
    // x_A* of the latest decision against the planner's own map.
    const Decision& d = inner_.last_decision();
    const PolicyEval& e = d.chosen == PolicyKind::kGlobal ? d.global : d.local;
    if (d.time_s != last_checked_) {
      last_checked_ = d.time_s;
      for (const auto& p : e.astar_path)
        if (inner_.map().StateAt(p) == CellState::kOccupied) ++through_occupied;
    }
    return c;
  }
  std::unique_ptr<Controller> Clone() const override { return nullptr; }
  int beyond_limits = 0, through_occupied = 0;

 private:
  Planner& inner_;
  double last_checked_ = -1.0;
};

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, ExploresAKnownRoomWithinLimits) {
  const auto world = test::MakeWorld(kRoom);
  PlannerConfig config;
  config.kind = GetParam();
  Planner planner(config, *world, 7);
  Checked checked(planner);
  const EpisodeRun run = RunEpisode(*world, checked, 7, 6 * 60.0, false);
  const double covered = run.final_state.coverage.CoveredM2(), free = world->FreeAreaM2();
  EXPECT_GE(covered, 0.9 * free) << GetParam() << " covered " << covered << " of " << free << " m2 in 6 minutes";
  EXPECT_EQ(checked.beyond_limits, 0);
  EXPECT_EQ(checked.through_occupied, 0);
  EXPECT_TRUE(run.final_state.alive);
}

INSTANTIATE_TEST_SUITE_P(EveryPlanner, Conformance, ::testing::ValuesIn(PlannerKindNames()));

// The hand-made worlds, by file name without ".json".
std::vector<std::string> ConformanceWorlds() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(std::string(MLDM_SOURCE_DIR) + "/scenarios/conformance"))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The share of the free area every planner must cover in 10 minutes, by world. Free area
// includes what lies beyond fences and drop-offs, seen but not all reachable, so the shares
// are well below 1. Each floor is 0.8 times the lowest share any planner reached over seeds 1
// to 4 (docs/PLANNER.md, "Conformance worlds"), rounded down to 0.05: a planner that freezes,
// paces or gives up early falls below it. A world without a floor of its own gets the lowest.
double CoveredShareFloor(const std::string& world) {
  static const std::map<std::string, double> floors{
      {"dead-end-corridors", 0.50}, {"dropoff-corridors", 0.45}, {"fence-gap-edge", 0.60},
      {"fence-gap-end", 0.45},      {"fence-gap-middle", 0.50},  {"fence-room-long-way", 0.35},
      {"narrow-doors", 0.50},       {"risky-shortcut", 0.20}};
  const auto it = floors.find(world);
  return it != floors.end() ? it->second : 0.20;
}

class ConformanceWorld : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(ConformanceWorld, ExploresWithoutFreezingOrHarm) {
  const auto& [world_name, kind] = GetParam();
  const sim::World world(sim::LoadScenario(std::string(MLDM_SOURCE_DIR) + "/scenarios/conformance/" + world_name + ".json"),
                         sim::SimParams{});
  PlannerConfig config;
  config.kind = kind;
  for (const std::uint64_t seed : {1u, 2u}) {
    Planner planner(config, world, seed);
    StillnessMonitor still(planner);
    const EpisodeRun run = RunEpisode(world, planner, seed, 10 * 60.0, false, &still);
    const auto& s = run.final_state;
    const std::string where = world_name + " " + kind + " seed " + std::to_string(seed);
    EXPECT_LT(still.longest_s(), 60.0) << where << ": stood within 0.3 m of (" << still.longest_at().x << ", "
                                       << still.longest_at().y << ") from " << still.longest_from_s() << " s for "
                                       << still.longest_s() << " s with frontiers left";
    EXPECT_TRUE(s.alive) << where << ": fell";
    const auto collisions = std::count_if(s.events.begin(), s.events.end(),
                                          [](const sim::Event& e) { return e.kind == sim::EventKind::kCollision; });
    EXPECT_EQ(collisions, 0) << where;
    EXPECT_GE(s.coverage.CoveredM2(), CoveredShareFloor(world_name) * world.FreeAreaM2())
        << where << ": covered " << s.coverage.CoveredM2() << " of " << world.FreeAreaM2() << " m2";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryPlannerEveryWorld, ConformanceWorld,
                         ::testing::Combine(::testing::ValuesIn(ConformanceWorlds()), ::testing::ValuesIn(PlannerKindNames())),
                         [](const auto& param_info) {
                           std::string n = std::get<0>(param_info.param) + "_" + std::get<1>(param_info.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

}  // namespace
}  // namespace mldm::planner
