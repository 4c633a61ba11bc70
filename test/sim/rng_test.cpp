#include "sim/rng.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace mldm::sim {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.NextU64(), b.NextU64());
}

TEST(Rng, NamedStreamsDiffer) {
  Rng a(42, "lidar"), b(42, "odometry"), c(43, "lidar");
  EXPECT_NE(a.NextU64(), b.NextU64());
  Rng a2(42, "lidar");
  EXPECT_NE(a2.NextU64(), c.NextU64());
}

TEST(Rng, KnownFirstValuesArePinned) {
  // Pinned so that a change to the generator, which would change every trajectory and
  // invalidate stored cases, cannot pass unnoticed.
  EXPECT_EQ(Mix64(0), 0xE220A8397B1DCDAFull);  // SplitMix64's published first output
  EXPECT_EQ(Rng(0).NextU64(), 0x422EA740D0977210ull);
  EXPECT_EQ(SplitSeed(1, "lidar"), 0x4F3BFF4C9F5ED175ull);
  EXPECT_DOUBLE_EQ(Rng(7).Normal(), -2.3003692145020063);
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(7);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - std::pow(sum / n, 2), 1.0 / 12, 0.002);
}

TEST(Rng, NormalMomentsAndTail) {
  Rng r(9);
  double sum = 0, sum2 = 0;
  int beyond2 = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const double z = r.Normal();
    sum += z;
    sum2 += z * z;
    beyond2 += std::fabs(z) > 2.0;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(static_cast<double>(beyond2) / n, 0.0455, 0.002);  // P(|Z| > 2)
}

TEST(Rng, BelowIsUniform) {
  Rng r(11);
  std::vector<int> counts(7);
  for (int i = 0; i < 70000; ++i) counts[r.Below(7)]++;
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Rng, CopyIsSnapshot) {
  Rng r(5);
  r.Normal();  // leaves a spare deviate in the state
  Rng copy = r;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(r.Normal(), copy.Normal());
}

}  // namespace
}  // namespace mldm::sim
