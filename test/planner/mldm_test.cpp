// Each branch of Algorithm 1 (planner/mldm.h) on hand-built cases.
#include "planner/mldm.h"

#include <gtest/gtest.h>

namespace mldm::planner {
namespace {

const MldmParams kParams;  // J_max = D_max = 4, floors 0.05 and 0.1, window 10 s, switch margin 0.25

TEST(Mldm, HistoryCountsFoundPoliciesInTheWindowOnly) {
  const std::deque<std::pair<double, bool>> h{{0.0, true}, {5.0, false}, {8.0, true}, {11.0, true}, {12.0, true}};
  EXPECT_EQ(PolicyHistory(h, 12.0, 10.0), 3);  // 0 s is outside the window, 5 s found nothing
  EXPECT_EQ(PolicyHistory(h, 10.0, 10.0), 2);  // at 10 s: 0 s and 8 s; later cycles do not count
  EXPECT_EQ(PolicyHistory({}, 3.0, 10.0), 0);
}

TEST(Mldm, PHatIsHOverJTimesDWithFloorsAndZeroWhenNotFound) {
  EXPECT_DOUBLE_EQ(PHat({true, 10.0, 2.0, 0.5}, 8, kParams), 8.0 / (2.0 * 0.5));
  EXPECT_DOUBLE_EQ(PHat({true, 10.0, 0.0, 0.0}, 4, kParams), 4.0 / (0.05 * 0.1));  // J = D = 0: the floors
  EXPECT_DOUBLE_EQ(PHat({true, 10.0, 0.01, 3.0}, 4, kParams), 4.0 / (0.05 * 3.0));
  EXPECT_EQ(PHat({false, 10.0, 1.0, 1.0}, 9, kParams), 0.0);
  EXPECT_EQ(PHat({true, 10.0, 1.0, 1.0}, 0, kParams), 0.0);  // never found in the window
}

TEST(Mldm, ArgmaxOfPHatTimesU) {
  const PolicyTerms local{true, 10.0, 1.0, 1.0}, global{true, 30.0, 1.0, 1.0};
  Decided d = Decide(local, 5.0, global, 2.0, kParams);  // 50 > 60? no: global
  EXPECT_EQ(d.choice, Choice::kGlobal);
  EXPECT_EQ(d.reason, "argmax");
  d = Decide(local, 7.0, global, 2.0, kParams);  // 70 > 60: local
  EXPECT_EQ(d.choice, Choice::kLocal);
  d = Decide(local, 6.0, global, 2.0, kParams);  // a tie goes to local
  EXPECT_EQ(d.choice, Choice::kLocal);
}

TEST(Mldm, SwitchMarginKeepsTheIncumbentUnlessTheOtherIsClearlyBetter) {
  // Local's P_hat U is 50, global's 60: 1.2 times as much.
  const PolicyTerms local{true, 10.0, 1.0, 1.0}, global{true, 30.0, 1.0, 1.0};
  MldmParams p = kParams;
  p.switch_margin = 0.0;  // Algorithm 1 as written: the argmax alone
  EXPECT_EQ(Decide(local, 5.0, global, 2.0, p, Choice::kLocal).choice, Choice::kGlobal);
  p.switch_margin = 0.25;  // local followed: it keeps the argmax (50 x 1.25 > 60)
  EXPECT_EQ(Decide(local, 5.0, global, 2.0, p, Choice::kLocal).choice, Choice::kLocal);
  EXPECT_EQ(Decide(local, 5.0, global, 2.0, p, Choice::kGlobal).choice, Choice::kGlobal);
  EXPECT_EQ(Decide(local, 5.0, global, 2.0, p, Choice::kNone).choice, Choice::kGlobal);  // no incumbent: no margin
  p.switch_margin = 0.1;  // 50 x 1.1 < 60: global is clearly better, switch
  EXPECT_EQ(Decide(local, 5.0, global, 2.0, p, Choice::kLocal).choice, Choice::kGlobal);
  // The overrides still apply to the kept policy: local kept by the margin but over J_max.
  p.switch_margin = 1.0;
  const PolicyTerms risky_local{true, 10.0, 4.5, 1.0};
  const Decided d = Decide(risky_local, 5.0, global, 2.0, p, Choice::kLocal);
  EXPECT_EQ(d.choice, Choice::kGlobal);
  EXPECT_EQ(d.reason, "j_max");
}

TEST(Mldm, RiskAboveJmaxSwitchesToTheOtherPolicy) {
  // Local wins the argmax but its J exceeds J_max: global (the local-to-global switch on risk).
  const PolicyTerms risky_local{true, 40.0, 4.5, 1.0}, global{true, 10.0, 1.0, 1.0};
  Decided d = Decide(risky_local, 2.0, global, 1.0, kParams);
  EXPECT_EQ(d.choice, Choice::kGlobal);
  EXPECT_EQ(d.reason, "j_max");
  // And the other way round.
  const PolicyTerms local{true, 10.0, 1.0, 1.0}, risky_global{true, 40.0, 4.01, 1.0};
  d = Decide(local, 1.0, risky_global, 2.0, kParams);
  EXPECT_EQ(d.choice, Choice::kLocal);
  EXPECT_EQ(d.reason, "j_max");
  // J exactly J_max is allowed.
  d = Decide({true, 40.0, 4.0, 1.0}, 2.0, global, 1.0, kParams);
  EXPECT_EQ(d.choice, Choice::kLocal);
  EXPECT_EQ(d.reason, "argmax");
}

TEST(Mldm, DiscrepancyAboveDmaxSwitchesToTheOtherPolicy) {
  const PolicyTerms global{true, 40.0, 1.0, 6.0}, local{true, 10.0, 1.0, 1.0};
  Decided d = Decide(local, 1.0, global, 2.0, kParams);  // global wins, but D = 6 > 4
  EXPECT_EQ(d.choice, Choice::kLocal);
  EXPECT_EQ(d.reason, "d_max");
  // Both limits broken: the risk is named.
  d = Decide(local, 1.0, {true, 40.0, 5.0, 6.0}, 2.0, kParams);
  EXPECT_EQ(d.reason, "j_max");
}

TEST(Mldm, OnlyOnePolicyOrNone) {
  const PolicyTerms found{true, 5.0, 9.0, 9.0}, missing{};
  Decided d = Decide(found, 1.0, missing, 0.0, kParams);  // over both limits, but nothing to switch to
  EXPECT_EQ(d.choice, Choice::kLocal);
  EXPECT_EQ(d.reason, "only");
  d = Decide(missing, 0.0, found, 1.0, kParams);
  EXPECT_EQ(d.choice, Choice::kGlobal);
  EXPECT_EQ(d.reason, "only");
  d = Decide(missing, 0.0, missing, 0.0, kParams);
  EXPECT_EQ(d.choice, Choice::kNone);
  EXPECT_EQ(d.reason, "none");
}

}  // namespace
}  // namespace mldm::planner
