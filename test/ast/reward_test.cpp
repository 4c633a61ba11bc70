#include "ast/reward.h"

#include <gtest/gtest.h>

namespace mldm::ast {
namespace {

StepResult Step(double ll, double distance, bool event = false) {
  StepResult r;
  r.log_likelihood = ll;
  r.distance = distance;
  r.event = event;
  return r;
}

TEST(StepReward, LogLikelihoodThenPenaltyForAMissAtTheEnd) {
  const RewardParams p;  // alpha 1e4, beta 1e3, no shaping
  EXPECT_DOUBLE_EQ(StepReward(p, Step(-1.5, 3.0), 4.0, false), -1.5);
  EXPECT_DOUBLE_EQ(StepReward(p, Step(-1.5, 3.0), 4.0, true), -1.5 - (1e4 + 1e3 * 3.0));
  // A failure at the end is not penalized.
  EXPECT_DOUBLE_EQ(StepReward(p, Step(-1.5, 0.0, true), 4.0, true), -1.5);
  const RewardParams q{.alpha = 10, .beta = 2};
  EXPECT_DOUBLE_EQ(StepReward(q, Step(-0.25, 0.5), 1.0, true), -0.25 - 11.0);
}

TEST(StepReward, ShapingIsTheChangeOfThePotentialAndTelescopes) {
  RewardParams p{.alpha = 0, .beta = 0, .shaping = 2.0, .gamma = 1.0};
  EXPECT_DOUBLE_EQ(StepReward(p, Step(-1.0, 3.0), 4.0, false), -1.0 + 2.0 * (4.0 - 3.0));
  // Over an episode with gamma = 1 the shaping adds w (d_0 - d_T) to the return, whatever the path.
  const double distances[] = {5.0, 4.0, 4.5, 2.0, 1.0};
  double with = 0.0, without = 0.0;
  RewardParams none = p;
  none.shaping = 0.0;
  for (int t = 1; t < 5; ++t) {
    with += StepReward(p, Step(-1.0, distances[t]), distances[t - 1], t == 4);
    without += StepReward(none, Step(-1.0, distances[t]), distances[t - 1], t == 4);
  }
  EXPECT_DOUBLE_EQ(with - without, 2.0 * (5.0 - 1.0));
  p.gamma = 0.5;
  EXPECT_DOUBLE_EQ(StepReward(p, Step(0.0, 3.0), 4.0, false), 2.0 * (4.0 - 0.5 * 3.0));
}

}  // namespace
}  // namespace mldm::ast
