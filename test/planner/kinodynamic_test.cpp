#include "planner/kinodynamic.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "planner/robot_map.h"
#include "sim/rng.h"
#include "sim/terrain.h"

namespace mldm::planner {
namespace {

const sim::RobotParams kRobot;

void ExpectWithinLimits(const KinoResult& r, double v0, double w0, const KinoParams& p) {
  double pv = v0, pw = w0;
  for (const auto& c : r.controls) {
    EXPECT_LE(std::fabs(c.v_mps), kRobot.max_speed_mps + 1e-9);
    EXPECT_LE(std::fabs(c.omega_rps), kRobot.max_turn_rate_rps + 1e-9);
    EXPECT_LE(std::fabs(c.v_mps - pv), kRobot.max_accel_mps2 * p.dt_s + 1e-9);
    EXPECT_LE(std::fabs(c.omega_rps - pw), kRobot.max_turn_accel_rps2 * p.dt_s + 1e-9);
    pv = c.v_mps;
    pw = c.omega_rps;
  }
}

TEST(Kinodynamic, GradientMatchesFiniteDifferences) {
  KinoParams p;
  const std::vector<sim::Vec2> path{{0, 0}, {2, 0}, {3, 2}, {3, 5}};
  sim::Rng rng(5);
  std::vector<double> u(2 * p.steps);
  for (int k = 0; k < p.steps; ++k) {
    u[k] = rng.Uniform(-0.5, 1.0);
    u[p.steps + k] = rng.Uniform(-1.0, 1.0);
  }
  std::vector<double> grad;
  KinoObjective(p, kRobot, {0, 0, 0.3}, 0.2, 0.1, path, nullptr, u, &grad);
  for (std::size_t i = 0; i < u.size(); ++i) {
    auto up = u, dn = u;
    const double h = 1e-6;
    up[i] += h;
    dn[i] -= h;
    const double fd = (KinoObjective(p, kRobot, {0, 0, 0.3}, 0.2, 0.1, path, nullptr, up, nullptr) -
                       KinoObjective(p, kRobot, {0, 0, 0.3}, 0.2, 0.1, path, nullptr, dn, nullptr)) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-5 * std::max(1.0, std::fabs(fd))) << "variable " << i;
  }
}

TEST(Kinodynamic, FollowsAStraightPathClosely) {
  KinoParams p;
  const KinoResult r = PlanKinodynamic(p, kRobot, {0, 0, 0}, p.ref_speed_mps, 0.0, {{0, 0}, {10, 0}});
  ExpectWithinLimits(r, p.ref_speed_mps, 0.0, p);
  EXPECT_LT(r.discrepancy_m, 0.05);
  EXPECT_NEAR(r.states.back().x, p.ref_speed_mps * p.steps * p.dt_s, 0.05);
  EXPECT_NEAR(r.states.back().y, 0.0, 1e-6);
}

TEST(Kinodynamic, ADemandingPathHasALargerDiscrepancy) {
  KinoParams p;
  // From rest, facing +x: a path straight ahead versus one that leaves backwards.
  const KinoResult easy = PlanKinodynamic(p, kRobot, {0, 0, 0}, 0.0, 0.0, {{0, 0}, {10, 0}});
  const KinoResult hard = PlanKinodynamic(p, kRobot, {0, 0, 0}, 0.0, 0.0, {{0, 0}, {-1, 0}, {-1, 10}});
  ExpectWithinLimits(easy, 0.0, 0.0, p);
  ExpectWithinLimits(hard, 0.0, 0.0, p);
  EXPECT_LT(easy.discrepancy_m, 0.2);  // 2 cm per point on average
  EXPECT_GT(hard.discrepancy_m, 10.0 * easy.discrepancy_m);
  for (const auto& c : hard.controls) EXPECT_GE(c.v_mps, 0.0);  // forward only: it turns instead
  EXPECT_GT(easy.states.back().x, 1.0);
}

TEST(Kinodynamic, LimitsHoldEvenFromAnExtremeStart) {
  for (const char* algorithm : {"gauss_newton", "slsqp", "ccsaq", "lbfgs"}) {
    KinoParams p;
    p.algorithm = algorithm;
    // Full speed, turning right hard, while the path leaves to the left.
    const KinoResult r = PlanKinodynamic(p, kRobot, {0, 0, 0}, kRobot.max_speed_mps, -kRobot.max_turn_rate_rps,
                                         {{0, 0}, {0, 5}});
    EXPECT_EQ(r.controls.size(), static_cast<std::size_t>(p.steps)) << algorithm;
    EXPECT_EQ(r.states.size(), static_cast<std::size_t>(p.steps + 1)) << algorithm;
    ExpectWithinLimits(r, kRobot.max_speed_mps, -kRobot.max_turn_rate_rps, p);
    EXPECT_GT(r.states.back().theta, 0.5) << algorithm;  // it has turned round toward the path
  }
}

TEST(Kinodynamic, WarmStartReachesTheSameOptimum) {
  KinoParams p;
  const std::vector<sim::Vec2> path{{0, 0}, {4, 0}, {4, 4}};
  const KinoResult cold = PlanKinodynamic(p, kRobot, {0, 0, 0}, 0.5, 0.0, path);
  const sim::Pose2 next = cold.states[1];
  const KinoResult warm = PlanKinodynamic(p, kRobot, next, cold.controls[0].v_mps, cold.controls[0].omega_rps,
                                          {next.position(), {4, 0}, {4, 4}}, nullptr, &cold);
  ExpectWithinLimits(warm, cold.controls[0].v_mps, cold.controls[0].omega_rps, p);
  const KinoResult fresh = PlanKinodynamic(p, kRobot, next, cold.controls[0].v_mps, cold.controls[0].omega_rps,
                                           {next.position(), {4, 0}, {4, 4}});
  EXPECT_NEAR(warm.cost, fresh.cost, 0.02 * fresh.cost + 1e-6);  // the same optimum either way
}

TEST(Kinodynamic, GaussNewtonReachesTheOptimumInFewEvaluations) {
  // On random paths, starts and wheel speeds: the Gauss-Newton solve at the default tolerance
  // ends within 3% of what L-BFGS reaches at a tight tolerance (the optimum, as far as either
  // finds it), and in a small fraction of L-BFGS's evaluations at the default tolerance.
  sim::Rng rng(21);
  double gn_cost = 0.0, tight_cost = 0.0;
  int gn_evaluations = 0, lbfgs_evaluations = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<sim::Vec2> path{{0, 0}};
    double heading = rng.Uniform(-1.0, 1.0);
    for (int k = 0; k < 4; ++k) {
      heading += rng.Uniform(-1.2, 1.2);
      const double len = rng.Uniform(0.5, 3.0);
      path.push_back(path.back() + sim::Vec2{std::cos(heading), std::sin(heading)} * len);
    }
    const sim::Pose2 start{0, 0, rng.Uniform(-1.5, 1.5)};
    const double v0 = rng.Uniform(0.0, 1.0), w0 = rng.Uniform(-1.0, 1.0);
    KinoParams gn;
    gn.algorithm = "gauss_newton";
    KinoParams lbfgs;
    lbfgs.algorithm = "lbfgs";
    KinoParams tight = lbfgs;
    tight.ftol_rel = 1e-10;
    tight.max_evaluations = 2000;
    const KinoResult a = PlanKinodynamic(gn, kRobot, start, v0, w0, path);
    const KinoResult b = PlanKinodynamic(lbfgs, kRobot, start, v0, w0, path);
    const KinoResult c = PlanKinodynamic(tight, kRobot, start, v0, w0, path);
    ExpectWithinLimits(a, v0, w0, gn);
    EXPECT_LE(a.cost, 1.10 * c.cost + 1e-4) << "trial " << trial;
    gn_cost += a.cost;
    tight_cost += c.cost;
    gn_evaluations += a.evaluations;
    lbfgs_evaluations += b.evaluations;
  }
  EXPECT_LE(gn_cost, 1.03 * tight_cost);
  std::printf("cost: gauss-newton %.4f, l-bfgs tight %.4f; evaluations: gauss-newton %d, l-bfgs %d\n", gn_cost, tight_cost,
              gn_evaluations, lbfgs_evaluations);
  EXPECT_LT(2 * gn_evaluations, lbfgs_evaluations);
}

TEST(Kinodynamic, TheClearanceFieldAloneGivesTheSameSolution) {
  // Between cycles the tracker keeps only the cost grid's clearances (CostGrid::ClearanceField):
  // x_kino planned with them must be the one planned with the whole grid, bit for bit, near walls.
  RobotMap map({0, 0}, {20, 10}, MapParams{});
  const auto& g = map.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) map.Set(x, y, CellState::kFree);
  for (double x = 4.0; x <= 16.0; x += 0.25) map.Set(g.CellX(x), g.CellY(3.1), CellState::kOccupied);
  const sim::TerrainBelief terrain(sim::GridSpec::Covering({0, 0}, {20, 10}, 0.5));
  const CostGrid full(map, terrain, sim::TerrainSensorParams{}, CostParams{}, {0, 0}, {20, 10}, 1.5);
  const CostGrid slim = full.ClearanceField();
  for (const char* algorithm : {"lbfgs", "gauss_newton"}) {
    KinoParams p;
    p.algorithm = algorithm;
    const std::vector<sim::Vec2> path{{2, 4}, {8, 3.6}, {14, 4.2}};
    const KinoResult a = PlanKinodynamic(p, kRobot, {2, 4, -0.1}, 0.6, 0.0, path, &full);
    const KinoResult b = PlanKinodynamic(p, kRobot, {2, 4, -0.1}, 0.6, 0.0, path, &slim);
    ASSERT_EQ(a.controls.size(), b.controls.size());
    for (std::size_t k = 0; k < a.controls.size(); ++k) {
      EXPECT_EQ(a.controls[k].v_mps, b.controls[k].v_mps) << algorithm << " step " << k;
      EXPECT_EQ(a.controls[k].omega_rps, b.controls[k].omega_rps) << algorithm << " step " << k;
    }
    EXPECT_EQ(a.cost, b.cost) << algorithm;
    const KinoResult none = PlanKinodynamic(p, kRobot, {2, 4, -0.1}, 0.6, 0.0, path);
    EXPECT_NE(a.cost, none.cost) << algorithm << ": the wall must matter for the test to mean anything";
  }
}

}  // namespace
}  // namespace mldm::planner
