#include "ast/disturbance.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace mldm::ast {
namespace {

TEST(NormalLogDensity, MatchesTheClosedForm) {
  // log of exp(-(x - m)^2 / (2 s^2)) / (s sqrt(2 pi)), computed the long way.
  for (double x : {-3.0, -0.5, 0.0, 1.25, 4.0})
    for (double s : {0.5, 1.0, 2.5}) {
      const double density = std::exp(-(x - 0.5) * (x - 0.5) / (2 * s * s)) / (s * std::sqrt(2 * std::numbers::pi));
      EXPECT_NEAR(NormalLogDensity(x, 0.5, s), std::log(density), 1e-12) << x << " " << s;
    }
  EXPECT_DOUBLE_EQ(NormalLogDensity(0.0, 0.0, 1.0), -0.5 * std::log(2 * std::numbers::pi));
}

const std::vector<Disturbance> kTwoDims = {{"a", 0.0, 1.0}, {"b", 2.0, 0.5}};

TEST(SampleDisturbance, SameSeedSameValuesAndLikelihoodsOfThoseValues) {
  std::vector<double> v1, v2;
  const DisturbanceSample s1 = SampleDisturbance(42, kTwoDims, nullptr, v1);
  const DisturbanceSample s2 = SampleDisturbance(42, kTwoDims, nullptr, v2);
  ASSERT_EQ(v1.size(), 2u);
  EXPECT_EQ(v1, v2);
  EXPECT_EQ(s1.log_likelihood, s2.log_likelihood);
  EXPECT_DOUBLE_EQ(s1.log_likelihood, NormalLogDensity(v1[0], 0.0, 1.0) + NormalLogDensity(v1[1], 2.0, 0.5));
  EXPECT_EQ(s1.proposal_log_likelihood, s1.log_likelihood);  // nominal: p = q
  SampleDisturbance(43, kTwoDims, nullptr, v2);
  EXPECT_NE(v1, v2);
}

TEST(SampleDisturbance, UnderAProposalReportsBothDensitiesOfWhatItDrew) {
  const Proposal q{{3.0, 2.0}, {0.5, 0.1}};
  std::vector<double> v, nominal_values;
  const DisturbanceSample s = SampleDisturbance(7, kTwoDims, &q, v);
  SampleDisturbance(7, kTwoDims, nullptr, nominal_values);
  // The same standard normals, moved and scaled: the proposal's values are the nominal ones
  // mapped through the change of mean and deviation.
  EXPECT_DOUBLE_EQ(v[0], 3.0 + 0.5 * nominal_values[0]);
  EXPECT_DOUBLE_EQ(s.log_likelihood, NormalLogDensity(v[0], 0.0, 1.0) + NormalLogDensity(v[1], 2.0, 0.5));
  EXPECT_DOUBLE_EQ(s.proposal_log_likelihood, NormalLogDensity(v[0], 3.0, 0.5) + NormalLogDensity(v[1], 2.0, 0.1));
  EXPECT_EQ(Proposal::Nominal(kTwoDims), (Proposal{{0.0, 2.0}, {1.0, 0.5}}));
}

TEST(SampleDisturbance, RejectsAProposalOfTheWrongShapeOrDeviation) {
  std::vector<double> v;
  const Proposal short_one{{0.0}, {1.0}};
  EXPECT_THROW(SampleDisturbance(1, kTwoDims, &short_one, v), std::invalid_argument);
  const Proposal zero_sd{{0.0, 0.0}, {1.0, 0.0}};
  EXPECT_THROW(SampleDisturbance(1, kTwoDims, &zero_sd, v), std::invalid_argument);
}

}  // namespace
}  // namespace mldm::ast
