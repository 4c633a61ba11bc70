#include "sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "sim/rng.h"
#include "test_worlds.h"

namespace mldm::sim {
namespace {

// Monte Carlo CVaR of clamp(X, 0, 1): the mean of the worst (1 - alpha) share of samples.
double SampledCvar(double mean, double sigma, double alpha, int n) {
  Rng r(1);
  std::vector<double> v(n);
  for (auto& x : v) x = std::clamp(r.Normal(mean, sigma), 0.0, 1.0);
  std::sort(v.begin(), v.end());
  const int k = static_cast<int>(std::floor(alpha * n));
  double s = 0;
  for (int i = k; i < n; ++i) s += v[i];
  return s / (n - k);
}

TEST(Cvar, MatchesSamplingAcrossRegimes) {
  for (const auto& [mean, sigma] : std::vector<std::pair<double, double>>{
           {0.2, 0.1}, {0.5, 0.3}, {-0.2, 0.2}, {0.95, 0.2}, {1.5, 0.1}, {0.0, 0.05}}) {
    for (double alpha : {0.5, 0.9, 0.95}) {
      EXPECT_NEAR(ClampedGaussianCvar(mean, sigma, alpha), SampledCvar(mean, sigma, alpha, 400000), 4e-3)
          << "mean " << mean << " sigma " << sigma << " alpha " << alpha;
    }
  }
}

TEST(Cvar, UnclampedGaussianClosedForm) {
  // Far from the clamp limits CVaR = mean + sigma * phi(z_alpha) / (1 - alpha).
  const double z = 1.2815515655446004;  // Phi^-1(0.9)
  const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
  EXPECT_NEAR(ClampedGaussianCvar(0.4, 0.02, 0.9), 0.4 + 0.02 * phi / 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(ClampedGaussianCvar(0.3, 0.0, 0.9), 0.3);
  EXPECT_GT(ClampedGaussianCvar(0.3, 0.1, 0.9), ClampedGaussianCvar(0.3, 0.05, 0.9));  // more doubt, more risk
}

TEST(TrueRisk, LinearThenClamped) {
  RiskModel m;
  EXPECT_DOUBLE_EQ(TrueRisk({}, m), 0.0);
  EXPECT_NEAR(TrueRisk({m.slope_crit_rad / 2, 0, 0}, m), 0.5, 1e-12);
  EXPECT_NEAR(TrueRisk({m.slope_crit_rad / 4, m.step_crit_m / 4, 0}, m), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(TrueRisk({0, 2.0, 0}, m), 1.0);
}

TEST(DistanceTransform, MatchesBruteForce) {
  const int nx = 37, ny = 23;
  std::vector<std::uint8_t> set(nx * ny, 0);
  Rng r(4);
  for (int k = 0; k < 12; ++k) set[r.Below(nx * ny)] = 1;
  const auto d = DistanceTransform(set, nx, ny);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      double best = 1e9;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (set[j * nx + i]) best = std::min(best, std::hypot(i - x, j - y));
      ASSERT_NEAR(d[y * nx + x], best, 1e-5) << x << "," << y;
    }
}

TEST(DistanceTransform, IsExactlyTheSquareRootOfTheLeastSquaredDistance) {
  // Bit for bit (the planner's results depend on it): float(sqrt(least squared distance in
  // cells)), on grids of every shape and density, the empty one included.
  Rng r(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int nx = 1 + static_cast<int>(r.Below(48)), ny = 1 + static_cast<int>(r.Below(48));
    const double density = std::pow(10.0, -3.0 * r.Uniform());
    std::vector<std::uint8_t> set(static_cast<std::size_t>(nx * ny), 0);
    for (auto& v : set) v = r.Uniform() < density;
    if (trial == 0) std::fill(set.begin(), set.end(), 0);
    const auto d = DistanceTransform(set, nx, ny);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        long best = -1;
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i)
            if (set[static_cast<std::size_t>(j * nx + i)]) {
              const long sq = static_cast<long>(i - x) * (i - x) + static_cast<long>(j - y) * (j - y);
              if (best < 0 || sq < best) best = sq;
            }
        const float want = best < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(std::sqrt(static_cast<double>(best)));
        ASSERT_EQ(d[static_cast<std::size_t>(y * nx + x)], want) << trial << ": " << x << "," << y;
      }
  }
}

TEST(DistanceTransform, BoundedIsExactBelowTheBoundAndTheBoundBeyond) {
  // The planner's cost grids stop the transform at what they read: below the bound every value
  // must be the unbounded one bit for bit, at or beyond it exactly the bound.
  Rng r(12);
  for (int trial = 0; trial < 300; ++trial) {
    const int nx = 1 + static_cast<int>(r.Below(60)), ny = 1 + static_cast<int>(r.Below(60));
    const int bound = 1 + static_cast<int>(r.Below(8));
    const double density = std::pow(10.0, -3.0 * r.Uniform());
    std::vector<std::uint8_t> set(static_cast<std::size_t>(nx * ny), 0);
    for (auto& v : set) v = r.Uniform() < density;
    if (trial == 0) std::fill(set.begin(), set.end(), 0);
    const auto exact = DistanceTransform(set, nx, ny);
    const auto bounded = DistanceTransform(set, nx, ny, bound);
    for (std::size_t k = 0; k < exact.size(); ++k) {
      const float want = exact[k] < static_cast<float>(bound) ? exact[k] : static_cast<float>(bound);
      ASSERT_EQ(bounded[k], want) << trial << ": cell " << k << ", bound " << bound;
    }
  }
}

TEST(TerrainField, RegionsPaintInOrderAndLethalDistanceIsExact) {
  const ScenarioSpec s = test::ParseInline(R"({
    "format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [20, 10]},
    "start": {"x": 1, "y": 1},
    "terrain": {"resolution_m": 0.5, "regions": [
      {"box": {"min": [2, 2], "max": [8, 8]}, "roughness_m": 0.1},
      {"box": {"min": [4, 4], "max": [6, 6]}, "slope_rad": 0.2},
      {"box": {"min": [15, 0], "max": [20, 10]}, "lethal": true, "step_m": 2}]}
  })");
  const TerrainField t(s);
  EXPECT_DOUBLE_EQ(t.FeaturesAt({3, 3}).roughness_m, 0.1);
  EXPECT_DOUBLE_EQ(t.FeaturesAt({5, 5}).slope_rad, 0.2);
  EXPECT_DOUBLE_EQ(t.FeaturesAt({5, 5}).roughness_m, 0.0);  // overwritten by the later region
  EXPECT_TRUE(t.IsLethal({16, 5}));
  EXPECT_FALSE(t.IsLethal({14.9, 5}));
  EXPECT_NEAR(t.DistanceToLethal({12.0, 5.0}, 10.0), 3.0, 1e-9);
  EXPECT_NEAR(t.DistanceToLethal({14.75, 3.3}, 10.0), 0.25, 1e-9);
  EXPECT_DOUBLE_EQ(t.DistanceToLethal({1.0, 5.0}, 2.0), 2.0);  // capped
  EXPECT_DOUBLE_EQ(t.DistanceToLethal({16.0, 5.0}, 2.0), 0.0);
}

}  // namespace
}  // namespace mldm::sim
