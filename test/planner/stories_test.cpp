// The paper's stories (docs/PLANNER.md, "The paper's stories"), each a scenario of
// scenarios/showcase/ run with MLDM and with HCP from the same seed:
//   Fig. 1: the global goal lies behind a fence; MLDM gives it up for a goal on its own side,
//           where HCP holds on to goals behind the fence;
//   Fig. 3: global to local, MLDM drops a distant global frontier for the local policy nearby;
//   Fig. 4: local to global, MLDM leaves the local policy when its path's risk exceeds J_max.
// Each asserts MLDM's decision at the stated moment (its reason, the policy before and after,
// and what the moment is about) and MLDM's lead in coverage over HCP at the end.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "planner/episode_runner.h"
#include "planner/mldm.h"
#include "planner/planner.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace mldm::planner {
namespace {

// The estimated pose at every tick: where the robot believed it was at each decision.
class PoseTrace final : public TickObserver {
 public:
  void AfterTick(const sim::World&, const sim::EpisodeState& state, const sim::StepResult&) override {
    poses.push_back(state.estimated_pose.position());
  }
  std::vector<sim::Vec2> poses;  // poses[k]: after tick k + 1
};

struct StoryRun {
  std::vector<Decision> decisions;
  std::vector<sim::Vec2> poses;
  double covered_m2 = 0.0;
  double tick_hz = 20.0;
  sim::Vec2 PoseAt(double t) const {
    const auto k = static_cast<std::size_t>(std::max<long long>(0, std::llround(t * tick_hz) - 1));
    return poses.empty() ? sim::Vec2{} : poses[std::min(k, poses.size() - 1)];
  }
};

StoryRun RunStory(const sim::World& world, const std::string& kind, std::uint64_t seed, double minutes) {
  PlannerConfig config;
  config.kind = kind;
  Planner planner(config, world, seed);
  planner.StartRecording();
  PoseTrace trace;
  const EpisodeRun run = RunEpisode(world, planner, seed, minutes * 60.0, false, &trace);
  return {planner.state().recorded, std::move(trace.poses), run.final_state.coverage.CoveredM2(), world.params().tick_hz};
}

// The decision made at `at_s` (within half a cycle) and the one before it.
std::pair<const Decision*, const Decision*> DecisionAt(const StoryRun& r, double at_s) {
  for (std::size_t i = 1; i < r.decisions.size(); ++i)
    if (std::fabs(r.decisions[i].time_s - at_s) < 0.26) return {&r.decisions[i - 1], &r.decisions[i]};
  return {nullptr, nullptr};
}

struct Story {
  std::string name, file;
  std::uint64_t seed;
  double minutes;
  double at_s;             // the moment of MLDM's decision
  std::string reason;      // its reason
  PolicyKind before, after;  // the policy chosen at the cycle before and at the moment
  double lead_m2;          // MLDM covers at least this much more than HCP by the end
  // What the moment must show beyond the reason and policies, given MLDM's run; and what
  // HCP's run must show.
  std::function<void(const StoryRun& mldm, const Decision& before, const Decision& at)> moment;
  std::function<void(const StoryRun& mldm, const StoryRun& hcp)> against_hcp;
};

std::string Where(const Decision& d) {
  const PolicyEval& e = d.Chosen();
  return std::to_string(d.time_s) + " s: " + PolicyName(d.chosen) + " (" + d.reason + ") to (" + std::to_string(e.goal.x) +
         ", " + std::to_string(e.goal.y) + ")";
}

// Fig. 1's fence: y = 20 from x = 0 to 30 in fence-room-long-way, the room behind it (y > 20,
// x < 30) reached only round the wall's east end.
bool BehindFence(sim::Vec2 p) { return p.y > 20.0 && p.x < 30.0; }
bool BeforeFence(sim::Vec2 p) { return p.y < 20.0; }

// The longest run of cycles, in seconds, in which the global policy was followed to a goal
// behind the fence while the robot stood before it.
double LongestBehindFence(const StoryRun& r) {
  double longest = 0.0, from = -1.0;
  for (const Decision& d : r.decisions) {
    const bool behind = d.chosen == PolicyKind::kGlobal && BehindFence(d.global.goal) && BeforeFence(r.PoseAt(d.time_s));
    if (behind && from < 0.0) from = d.time_s;
    if (!behind) from = -1.0;
    if (behind) longest = std::max(longest, d.time_s - from);
  }
  return longest;
}

std::vector<Story> Stories() {
  return {
      {"Fig1Fence", "conformance/fence-room-long-way", 1, 10, 20.0, "argmax", PolicyKind::kGlobal, PolicyKind::kLocal, 300.0,
       [](const StoryRun& mldm, const Decision& before, const Decision& at) {
         // It was following the global policy to a goal behind the fence, from before it, and
         // now heads for a goal on its own side.
         EXPECT_TRUE(BehindFence(before.global.goal)) << Where(before);
         EXPECT_TRUE(BeforeFence(mldm.PoseAt(at.time_s)));
         EXPECT_TRUE(BeforeFence(at.Chosen().goal)) << Where(at);
       },
       [](const StoryRun& mldm, const StoryRun& hcp) {
         // HCP holds on to goals behind the fence longer than MLDM ever does.
         EXPECT_GT(LongestBehindFence(hcp), LongestBehindFence(mldm) + 10.0);
       }},
      {"Fig3GlobalToLocal", "showcase/side-rooms", 21, 3, 153.0, "argmax", PolicyKind::kGlobal, PolicyKind::kLocal, 30.0,
       [](const StoryRun& mldm, const Decision& before, const Decision& at) {
         // The local goal is nearer than the global frontier it drops, and the global policy
         // was still there to follow (the local policy won the argmax of P_hat U).
         const sim::Vec2 robot = mldm.PoseAt(at.time_s);
         EXPECT_TRUE(at.global.found);
         EXPECT_LT(sim::Norm(at.local.goal - robot), sim::Norm(before.global.goal - robot)) << Where(before) << " then " << Where(at);
         EXPECT_GE(at.local.p_hat * at.local.utility, at.global.p_hat * at.global.utility);
       },
       nullptr},
      {"Fig4LocalToGlobal", "showcase/risky-clutter", 4, 3, 10.0, "j_max", PolicyKind::kLocal, PolicyKind::kGlobal, 30.0,
       [](const StoryRun&, const Decision&, const Decision& at) {
         // The local policy won the argmax but its path's risk is over J_max.
         EXPECT_GT(at.local.risk, PlannerConfig{}.kinds.Of<MldmParams>("mldm").j_max);
         EXPECT_GE(at.local.p_hat * at.local.utility, at.global.p_hat * at.global.utility);
         EXPECT_LE(at.global.risk, PlannerConfig{}.kinds.Of<MldmParams>("mldm").j_max);
       },
       nullptr},
  };
}

class PaperStory : public ::testing::TestWithParam<Story> {};

TEST_P(PaperStory, MldmDecidesAtTheMomentAndCoversMoreThanHcp) {
  const Story& s = GetParam();
  const sim::World world(sim::LoadScenario(std::string(MLDM_SOURCE_DIR) + "/scenarios/" + s.file + ".json"),
                         sim::SimParams{});
  const StoryRun mldm = RunStory(world, "mldm", s.seed, s.minutes);
  const StoryRun hcp = RunStory(world, "hcp", s.seed, s.minutes);
  const auto [before, at] = DecisionAt(mldm, s.at_s);
  ASSERT_NE(at, nullptr) << "no decision at " << s.at_s << " s";
  EXPECT_STREQ(PolicyName(before->chosen), PolicyName(s.before)) << Where(*before);
  EXPECT_STREQ(PolicyName(at->chosen), PolicyName(s.after)) << Where(*at);
  EXPECT_EQ(at->reason, s.reason) << Where(*at);
  s.moment(mldm, *before, *at);
  if (s.against_hcp) s.against_hcp(mldm, hcp);
  EXPECT_GE(mldm.covered_m2 - hcp.covered_m2, s.lead_m2) << "MLDM " << mldm.covered_m2 << " m2, HCP " << hcp.covered_m2 << " m2";
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperStory, ::testing::ValuesIn(Stories()), [](const auto& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace mldm::planner
