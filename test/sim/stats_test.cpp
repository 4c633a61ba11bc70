#include "sim/stats.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mldm::sim {
namespace {

TEST(Stats, IncompleteBetaAgainstClosedForms) {
  // I_x(1, 1) = x; I_x(2, 3) = 6x^2 - 8x^3 + 3x^4; I_x(a, 1) = x^a.
  for (double x : {0.0, 0.1, 0.5, 0.77, 1.0}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, x), x, 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, x), 6 * x * x - 8 * x * x * x + 3 * x * x * x * x, 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, x), std::pow(x, 3.5), 1e-13);
  }
  EXPECT_NEAR(InverseRegularizedIncompleteBeta(2, 3, 0.6875), 0.5, 1e-12);
  EXPECT_THROW(RegularizedIncompleteBeta(0, 1, 0.5), std::invalid_argument);
}

TEST(Stats, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.776445105, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 30), 2.042272456, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.05, 10), -1.812461123, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 1e7), 1.959963985, 1e-6);  // the normal limit
}

TEST(Stats, MeanIntervalIsMeanPlusMinusTSOverRootN) {
  const Interval i = MeanInterval({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(i.mean, 3.0);
  EXPECT_NEAR(i.hi - i.mean, 2.776445105 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(i.mean - i.lo, i.hi - i.mean, 1e-12);
  const Interval one = MeanInterval({7});
  EXPECT_EQ(one.lo, 7.0);
  EXPECT_EQ(one.hi, 7.0);
  EXPECT_EQ(MeanInterval({}).n, 0);
}

}  // namespace
}  // namespace mldm::sim

TEST(Stats, NormalQuantilesMatchTables) {
  // Standard table values.
  EXPECT_NEAR(mldm::sim::NormalQuantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(mldm::sim::NormalQuantile(0.995), 2.5758293035489004, 1e-12);
  EXPECT_NEAR(mldm::sim::NormalQuantile(0.01), -2.3263478740408408, 1e-12);
  EXPECT_NEAR(mldm::sim::NormalQuantile(1e-10), -6.361340902404056, 1e-10);
  EXPECT_NEAR(mldm::sim::NormalQuantile(0.5), 0.0, 1e-15);
  EXPECT_TRUE(std::isinf(mldm::sim::NormalQuantile(1.0)));
  for (double p : {1e-6, 0.003, 0.2, 0.7, 0.999})
    EXPECT_NEAR(mldm::sim::NormalCdf(mldm::sim::NormalQuantile(p)), p, 1e-14 + 1e-12 * p);
}
