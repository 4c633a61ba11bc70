// Plugin systems (search/plugin.h): the example's ring walk loaded from its shared library and
// run as a search::System. Its fingerprint follows the trajectory and survives Save/Restore,
// its event is the failure's step, its parameters are read and checked like walk1d's, and a
// plugin system unknown to the process is an InputError that says to load it.
#include "search/plugin.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ast/trace.h"
#include "search/system_factory.h"
#include "sim/input.h"

namespace mldm::search {
namespace {

SystemSpec Ring(nlohmann::json configuration = nlohmann::json::object()) {
  LoadPlugin(MLDM_RING_PLUGIN);  // once per process: later loads of the same file do nothing
  SystemSpec spec;
  spec.kind = "ring_walk";
  spec.configuration = std::move(configuration);
  return spec;
}

// Steps `sim` from Reset(reset) with `actions` (as far as the episode goes); the results.
std::vector<ast::StepResult> RunSteps(System& sim, std::uint64_t reset, const std::vector<std::uint64_t>& actions) {
  sim.Reset(reset);
  std::vector<ast::StepResult> out;
  for (const std::uint64_t a : actions) {
    out.push_back(sim.Step(a));
    if (out.back().done) break;
  }
  return out;
}

TEST(Plugin, TheRingWalkRunsAsASystem) {
  SystemFactory factory(Ring(), "test");
  const auto sim = factory.Make();
  EXPECT_EQ(sim->Kind(), "ring_walk");
  EXPECT_EQ(sim->EventKinds(), std::vector<std::string>{"escape"});
  ASSERT_EQ(sim->Disturbances().size(), 2u);
  EXPECT_TRUE(sim->AcceptsProposal());
  EXPECT_DOUBLE_EQ(sim->Distance(), 9.0);  // the default radius, from the origin
  // Every parameter is kept, with its default.
  EXPECT_EQ(PluginSystemFactory("ring_walk", nlohmann::json::object(), "test").ConfigurationJson(),
            (nlohmann::json{{"horizon", 12}, {"radius", 9.0}, {"sigma", 1.0}}));
  // 12 steps at most, each with the log-density of two standard normals.
  const std::vector<std::uint64_t> actions = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14};
  const auto steps = RunSteps(*sim, 7, actions);
  ASSERT_LE(steps.size(), 12u);
  EXPECT_TRUE(steps.back().done);
  const std::span<const double> d = sim->LastDisturbance();
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(steps.back().log_likelihood, -std::log(2 * M_PI) - 0.5 * (d[0] * d[0] + d[1] * d[1]), 1e-12);
}

TEST(Plugin, TheFingerprintFollowsTheTrajectoryAndSurvivesSnapshots) {
  SystemFactory factory(Ring(), "test");
  const auto a = factory.Make();
  const auto b = factory.Make();
  const std::vector<std::uint64_t> actions = {11, 12, 13, 14, 15, 16};
  RunSteps(*a, 1, actions);
  RunSteps(*b, 1, actions);
  EXPECT_EQ(a->TrajectoryFingerprint(), b->TrajectoryFingerprint());
  std::vector<std::uint64_t> other = actions;
  other[3] = 99;
  RunSteps(*b, 1, other);
  EXPECT_NE(a->TrajectoryFingerprint(), b->TrajectoryFingerprint());
  RunSteps(*b, 2, actions);  // another reset seed is another start
  EXPECT_NE(a->TrajectoryFingerprint(), b->TrajectoryFingerprint());
  // Save after three steps, go elsewhere, restore and finish: as straight through.
  b->Reset(1);
  for (int i = 0; i < 3; ++i) b->Step(actions[static_cast<std::size_t>(i)]);
  const auto snapshot = b->Save();
  b->Step(1234);
  b->Restore(*snapshot);
  for (std::size_t i = 3; i < actions.size(); ++i) b->Step(actions[i]);
  EXPECT_EQ(a->TrajectoryFingerprint(), b->TrajectoryFingerprint());
}

TEST(Plugin, AnEscapeIsAnEventAtItsStep) {
  // A small ring: random actions escape it within a few steps.
  SystemFactory factory(Ring({{"radius", 0.5}, {"horizon", 50}}), "test");
  const auto sim = factory.Make();
  const auto steps = RunSteps(*sim, 1, {21, 22, 23, 24, 25, 26, 27, 28, 29, 30});
  ASSERT_TRUE(steps.back().event);
  const EventInfo e = sim->Event();
  EXPECT_TRUE(e.happened);
  EXPECT_EQ(e.kind, "escape");
  EXPECT_EQ(e.time_s, static_cast<double>(steps.size()));
  EXPECT_EQ(e.x, e.time_s);
  EXPECT_EQ(steps.back().distance, 0.0);
  // A case replays it: the trace of those steps fails again with the same fingerprint.
  const auto again = factory.Make();
  ast::Trace trace;
  trace.reset_seed = 1;
  trace.actions = {21, 22, 23, 24, 25, 26, 27, 28, 29, 30};
  trace.actions.resize(steps.size());
  ast::Replay(*again, trace);
  EXPECT_EQ(again->TrajectoryFingerprint(), sim->TrajectoryFingerprint());
  EXPECT_TRUE(again->Event().happened);
}

TEST(Plugin, BadParametersAndUnknownSystemsAreInputErrors) {
  EXPECT_THROW(SystemFactory(Ring({{"radius", -1.0}}), "test"), sim::InputError);
  EXPECT_THROW(SystemFactory(Ring({{"radios", 3.0}}), "test"), sim::InputError);
  EXPECT_THROW(SystemFactory(Ring({{"horizon", "long"}}), "test"), sim::InputError);
  SystemSpec unknown = Ring();
  unknown.kind = "ring_walk_2";
  try {
    ValidateSystemSpec(unknown, "case.json");
    ADD_FAILURE() << "an unknown system was accepted";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ring_walk_2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("loaded (ring_walk)"), std::string::npos) << e.what();  // what is loaded
  }
  // Loading the same plugin again is a no-op; a missing one is an error naming --plugin.
  EXPECT_NO_THROW(LoadPlugin(MLDM_RING_PLUGIN));
  EXPECT_EQ(PluginSystemNames(), std::vector<std::string>{"ring_walk"});
  EXPECT_EQ(PluginOfSystem("ring_walk"), MLDM_RING_PLUGIN);
  try {
    LoadPlugin("/nonexistent/libnothing.so");
    ADD_FAILURE() << "a missing plugin was loaded";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--plugin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mldm::search
