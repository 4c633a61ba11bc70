#include "sim/episode.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "planner/controller.h"
#include "test_worlds.h"

namespace mldm::sim {
namespace {

std::vector<std::uint64_t> Trajectory(const World& w, EpisodeState s, planner::Controller& c, int ticks) {
  std::vector<std::uint64_t> out;
  bool scanned = true;
  for (int i = 0; i < ticks; ++i) {
    scanned = Step(w, s, c.Command(w, s, scanned)).scanned;
    out.push_back(Fingerprint(s));
  }
  return out;
}

TEST(Determinism, SameSeedSameTrajectoryOtherSeedOther) {
  const World w(LoadScenario("cave"), SimParams{});
  planner::WanderController a(5, w.params().robot), b(5, w.params().robot), c(6, w.params().robot);
  const auto ta = Trajectory(w, Reset(w, 5), a, 1200);
  const auto tb = Trajectory(w, Reset(w, 5), b, 1200);
  const auto tc = Trajectory(w, Reset(w, 6), c, 1200);
  EXPECT_EQ(ta, tb);
  EXPECT_NE(ta.back(), tc.back());
}

TEST(Determinism, RestoredSnapshotReplaysBitForBit) {
  const World w(LoadScenario("maze"), SimParams{});
  EpisodeState s = Reset(w, 11);
  planner::WanderController ctrl(11, w.params().robot);
  bool scanned = true;
  for (int i = 0; i < 600; ++i) scanned = Step(w, s, ctrl.Command(w, s, scanned)).scanned;
  // Snapshot = a copy of the state (and of the controller, which has its own state).
  const EpisodeState snapshot = s;
  const auto ctrl_snapshot = ctrl.Clone();
  bool scanned_snapshot = scanned;
  std::vector<std::uint64_t> first;
  for (int i = 0; i < 900; ++i) {
    scanned = Step(w, s, ctrl.Command(w, s, scanned)).scanned;
    first.push_back(Fingerprint(s));
  }
  EpisodeState restored = snapshot;
  auto ctrl2 = ctrl_snapshot->Clone();
  std::vector<std::uint64_t> second;
  for (int i = 0; i < 900; ++i) {
    scanned_snapshot = Step(w, restored, ctrl2->Command(w, restored, scanned_snapshot)).scanned;
    second.push_back(Fingerprint(restored));
  }
  EXPECT_EQ(first, second);
  EXPECT_EQ(restored.robot, s.robot);
  EXPECT_EQ(restored.coverage.covered_cells(), s.coverage.covered_cells());
  EXPECT_TRUE(restored.coverage.cells().ContentEquals(s.coverage.cells()));
  EXPECT_TRUE(restored.terrain_belief.cells().ContentEquals(s.terrain_belief.cells()));
}

TEST(Dynamics, CommandsAreLimited) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  const RobotParams& rp = w->params().robot;
  EpisodeState s = Reset(*w, 1);
  const double dt = w->params().dt_s();
  double prev_v = 0, prev_w = 0;
  for (int i = 0; i < 100; ++i) {
    const Pose2 before = s.robot.pose;
    Step(*w, s, {5.0, (i < 50 ? 10.0 : -10.0)});
    EXPECT_LE(std::fabs(s.robot.v_mps), rp.max_speed_mps + 1e-12);
    EXPECT_LE(std::fabs(s.robot.omega_rps), rp.max_turn_rate_rps + 1e-12);
    EXPECT_LE(std::fabs(s.robot.v_mps - prev_v), rp.max_accel_mps2 * dt + 1e-12);
    EXPECT_LE(std::fabs(s.robot.omega_rps - prev_w), rp.max_turn_accel_rps2 * dt + 1e-12);
    // Smooth floor: no slip, so the ground speed is the wheel speed.
    EXPECT_LE(Norm(s.robot.pose.position() - before.position()), rp.max_speed_mps * dt + 1e-12);
    prev_v = s.robot.v_mps;
    prev_w = s.robot.omega_rps;
  }
  EXPECT_DOUBLE_EQ(s.robot.v_mps, rp.max_speed_mps);
  // NaN commands are treated as stop, not propagated into the state.
  Step(*w, s, {std::nan(""), std::nan("")});
  EXPECT_TRUE(std::isfinite(s.robot.pose.x));
}

// Drives straight for 8 s and returns the lateral deviation from the commanded line and the
// distance covered along it.
std::pair<double, double> DriveStraight(const char* roughness) {
  const std::string text = std::string(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [40, 20]},
      "start": {"x": 5, "y": 10}, "terrain": {"default": {"roughness_m": )") + roughness + "}}}";
  const auto w = test::MakeWorld(text);
  EpisodeState s = Reset(*w, 2);
  for (int i = 0; i < 160; ++i) Step(*w, s, {1.0, 0.0});
  return {std::fabs(s.robot.pose.y - 10.0), s.robot.pose.x - 5.0};
}

TEST(Dynamics, SlipGrowsWithRoughness) {
  const auto [dev_smooth, along_smooth] = DriveStraight("0.0");
  const auto [dev_rough, along_rough] = DriveStraight("0.12");
  EXPECT_LT(dev_smooth, 1e-9);
  EXPECT_GT(dev_rough, 0.02);
  EXPECT_LT(along_rough, along_smooth - 0.5);  // wheels spin: less ground covered
}

TEST(Events, CollisionIsRecordedOnceAndStopsTheRobot) {
  const auto w = test::MakeWorld(test::kOpenRoom);
  EpisodeState s = Reset(*w, 1);
  for (int i = 0; i < 400; ++i) Step(*w, s, {1.0, 0.0});  // toward the wall at x = 30
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].kind, EventKind::kCollision);
  EXPECT_NEAR(s.events[0].where.x, 29.5, 0.06);  // front of the footprint at the wall
  EXPECT_LT(s.events[0].time_s, 16.0);
  EXPECT_EQ(s.min_obstacle_clearance_m, 0.0);
  EXPECT_TRUE(s.alive);
  EXPECT_LT(s.robot.pose.x, 29.5);
}

TEST(Events, HazardEndsTheRobotAndClearanceShrinksToIt) {
  const auto w = test::MakeWorld(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 10]},
      "start": {"x": 5, "y": 5}, "terrain": {"regions": [{"box": {"min": [12, 0], "max": [30, 10]}, "lethal": true, "step_m": 2}]}})");
  EpisodeState s = Reset(*w, 1);
  EXPECT_DOUBLE_EQ(s.lethal_clearance_m, 2.0);  // capped at 2 m
  double last = s.lethal_clearance_m;
  bool shrinking = true;
  while (s.alive && s.tick < 400) {
    Step(*w, s, {1.0, 0.0});
    if (s.alive) shrinking = shrinking && s.lethal_clearance_m <= last + 1e-12;
    last = s.lethal_clearance_m;
  }
  EXPECT_TRUE(shrinking);
  EXPECT_FALSE(s.alive);
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].kind, EventKind::kHazard);
  EXPECT_NEAR(s.events[0].where.x, 12.0, 0.06);
  const Pose2 stopped = s.robot.pose;
  Step(*w, s, {1.0, 0.0});
  EXPECT_EQ(s.robot.pose, stopped);
}

TEST(Localization, ErrorStaysBoundedAndGrowsWithSlip) {
  auto max_error = [](const char* roughness) {
    const std::string text = std::string(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [60, 60]},
        "start": {"x": 30, "y": 30}, "terrain": {"default": {"roughness_m": )") + roughness + "}}}";
    const auto w = test::MakeWorld(text);
    EpisodeState s = Reset(*w, 4);
    double worst = 0;
    for (int i = 0; i < 1200; ++i) {
      Step(*w, s, {0.8, 0.3});  // circles of radius 2.7 m
      worst = std::max(worst, Norm(s.estimated_pose.position() - s.robot.pose.position()));
    }
    return worst;
  };
  const double smooth = max_error("0.0"), rough = max_error("0.1");
  EXPECT_LT(smooth, 0.1);
  EXPECT_GT(smooth, 0.0);
  EXPECT_GT(rough, 2 * smooth);
  EXPECT_LT(rough, 1.0);
}

TEST(TerrainSensor, BeliefConvergesAndUnknownIsRisky) {
  const auto w = test::MakeWorld(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 30]},
      "start": {"x": 15, "y": 15}, "terrain": {"regions": [{"box": {"min": [16, 14], "max": [18, 16]}, "slope_rad": 0.3}]}})");
  EpisodeState s = Reset(*w, 8);
  for (int i = 0; i < 400; ++i) Step(*w, s, {0.0, 0.0});  // 20 s standing still
  const TerrainSensorParams& p = w->params().terrain_sensor;
  const GridSpec& g = s.terrain_belief.grid();
  const int sx = g.CellX(17.0), sy = g.CellY(15.0);
  const auto belief = s.terrain_belief.At(sx, sy);
  EXPECT_NEAR(belief.slope_rad, 0.3, 0.02);
  const double truth = TrueRisk({0.3, 0, 0}, p.risk);
  const double perceived = s.terrain_belief.PerceivedRisk(sx, sy, p);
  EXPECT_GT(perceived, truth - 0.05);  // CVaR sits at or above the mean
  EXPECT_LT(perceived, truth + 0.25);
  EXPECT_FALSE(s.terrain_belief.Observed(g.CellX(2.0), g.CellY(2.0)));  // out of range
  EXPECT_DOUBLE_EQ(s.terrain_belief.PerceivedRisk(g.CellX(2.0), g.CellY(2.0), p), 1.0);
  // Flat ground near the robot is believed safe.
  EXPECT_LT(s.terrain_belief.PerceivedRisk(g.CellX(13.0), g.CellY(15.0), p), 0.3);
}

}  // namespace
}  // namespace mldm::sim

namespace mldm::sim {
namespace {

TEST(Lidar, FencesReturnPointsOnlyAtCloseRange) {
  SimParams quiet;
  quiet.lidar.range_noise_m = 0.0;
  const auto near = test::MakeWorld(std::string(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 20]},
      "start": {"x": 14, "y": 10}, "fences": [{"chain": [[15, 0], [15, 20]]}]})"), quiet);
  const auto far = test::MakeWorld(std::string(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 20]},
      "start": {"x": 12, "y": 10}, "fences": [{"chain": [[15, 0], [15, 20]]}]})"), quiet);
  const EpisodeState sn = Reset(*near, 1), sf = Reset(*far, 1);
  const std::size_t ahead = 180;  // beam angle 0: straight ahead
  EXPECT_NEAR(sn.scan[ahead], 1.0, 1e-4);   // 1 m from the fence: it returns a point
  EXPECT_NEAR(sf.scan[ahead], 18.0, 1e-4);  // 3 m away: seen through, the far wall at x = 30
  // Coverage sees through the fence at any range.
  EXPECT_TRUE(sn.coverage.Covered(sn.coverage.grid().CellX(17.0), sn.coverage.grid().CellY(10.0)));
  SimParams blind = quiet;
  blind.lidar.fence_detect_range_m = 0.0;
  const auto never = test::MakeWorld(std::string(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [30, 20]},
      "start": {"x": 14, "y": 10}, "fences": [{"chain": [[15, 0], [15, 20]]}]})"), blind);
  EXPECT_NEAR(Reset(*never, 1).scan[ahead], 16.0, 1e-4);
}

}  // namespace
}  // namespace mldm::sim
