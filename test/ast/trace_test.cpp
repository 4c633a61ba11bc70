#include "ast/trace.h"

#include <gtest/gtest.h>

#include "ast/walk1d.h"

namespace mldm::ast {
namespace {

Trace Failure(std::vector<std::uint64_t> actions, double ll) {
  Trace t;
  t.actions = std::move(actions);
  t.log_likelihood = ll;
  t.event = true;
  return t;
}

TEST(TopTraces, KeepsTheKMostLikelyDistinctFailuresBestFirst) {
  TopTraces top(3);
  EXPECT_TRUE(top.Insert(Failure({1}, -5)));
  EXPECT_TRUE(top.Insert(Failure({2}, -3)));
  EXPECT_FALSE(top.Insert(Failure({2}, -3)));  // the same actions again
  EXPECT_TRUE(top.Insert(Failure({3}, -7)));
  EXPECT_FALSE(top.Admits(-8));
  EXPECT_FALSE(top.Insert(Failure({4}, -8)));  // below the third
  EXPECT_TRUE(top.Insert(Failure({5}, -4)));   // pushes out -7
  ASSERT_EQ(top.traces().size(), 3u);
  EXPECT_EQ(top.traces()[0].actions, std::vector<std::uint64_t>{2});
  EXPECT_EQ(top.traces()[1].actions, std::vector<std::uint64_t>{5});
  EXPECT_EQ(top.traces()[2].actions, std::vector<std::uint64_t>{1});
  // A tie keeps the earlier one ahead.
  EXPECT_TRUE(top.Insert(Failure({6}, -3)));
  EXPECT_EQ(top.traces()[0].actions, std::vector<std::uint64_t>{2});
  EXPECT_EQ(top.traces()[1].actions, std::vector<std::uint64_t>{6});
}

TEST(TopTraces, TheSameSeedsUnderDifferentProposalsAreDistinct) {
  TopTraces top(5);
  Trace a = Failure({1, 2}, -2), b = a;
  b.proposals = {Proposal{{1.0}, {1.0}}, Proposal{{1.0}, {1.0}}};
  EXPECT_TRUE(top.Insert(a));
  EXPECT_TRUE(top.Insert(b));
}

TEST(Replay, RebuildsWhatTheActionsDidAndStopsAtTheEnd) {
  Walk1d w;
  Trace t;
  t.actions = {11, 12, 13};
  const Trace r = Replay(w, t);
  EXPECT_EQ(r.actions, t.actions);
  ASSERT_EQ(r.log_likelihoods.size(), 3u);
  EXPECT_EQ(r.log_likelihood, r.log_likelihoods[0] + r.log_likelihoods[1] + r.log_likelihoods[2]);
  EXPECT_FALSE(r.event);
  EXPECT_EQ(r.distance, w.Distance());
  EXPECT_EQ(Replay(w, r), r);
  const auto j = ToJson(r);
  EXPECT_EQ(j.at("actions").size(), 3u);
  EXPECT_EQ(j.at("event_step"), 0);
  EXPECT_FALSE(j.contains("proposals"));
}

}  // namespace
}  // namespace mldm::ast
