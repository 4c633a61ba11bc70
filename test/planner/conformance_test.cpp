// One conformance test run against every planner (in the manner of OMPL's PlannerTest): each
// must explore a known room, never command beyond the robot's limits, and never plan x_A*
// through cells its own map knows to be occupied.
#include <gtest/gtest.h>

#include "planner/episode_runner.h"
#include "planner/planner.h"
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

}  // namespace
}  // namespace mldm::planner
