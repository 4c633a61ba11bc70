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
}

TEST(TraceJson, RoundTripsExactlyWithSeedsAsStrings) {
  Trace t;
  t.reset_seed = 18446744073709551615ull;  // above 2^53: a JSON number would lose it
  t.actions = {9007199254740993ull, 1, 0};
  t.log_likelihoods = {-0.1, -2.5e-17, -3.0};
  t.log_likelihood = TotalLogLikelihood(t.log_likelihoods);
  t.event = true;
  t.event_kind = "crossing";
  t.distance = 0.0;
  const nlohmann::json j = TraceToJson(t);
  EXPECT_EQ(j.at("actions")[0], "9007199254740993");
  EXPECT_EQ(j.at("reset_seed"), "18446744073709551615");
  EXPECT_FALSE(j.contains("proposals"));
  const nlohmann::json text = nlohmann::json::parse(j.dump());
  EXPECT_EQ(TraceFromJson(sim::JsonNode(text, "f.json")), t);
  t.proposals = {Proposal{{0.5}, {2.0}}, Proposal{{-1.0}, {1.0}}, Proposal{{0.0}, {1.5}}};
  const nlohmann::json with = nlohmann::json::parse(TraceToJson(t).dump());
  EXPECT_EQ(TraceFromJson(sim::JsonNode(with, "f.json")), t);
  // A trace without a failure has the event "".
  Trace none = t;
  none.event = false;
  none.event_kind.clear();
  none.distance = 1.25;
  const nlohmann::json n = nlohmann::json::parse(TraceToJson(none).dump());
  EXPECT_EQ(TraceFromJson(sim::JsonNode(n, "f.json")), none);
}

TEST(TraceJson, BadFieldsAreInputErrorsNamingTheField) {
  Trace t;
  t.actions = {1, 2};
  t.log_likelihoods = {-1.0, -2.0};
  t.log_likelihood = -3.0;
  const nlohmann::json good = TraceToJson(t);
  auto message = [](nlohmann::json j) {
    try {
      TraceFromJson(sim::JsonNode(j, "c.json", "trace"));
    } catch (const sim::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json j = good;
  j["actions"][1] = 2;  // a number, not a string
  EXPECT_NE(message(j).find("trace.actions[1]"), std::string::npos) << message(j);
  j = good;
  j["actions"] = nlohmann::json::array();
  EXPECT_NE(message(j).find("at least one action"), std::string::npos) << message(j);
  j = good;
  j["actions"][0] = "0x1g";
  EXPECT_NE(message(j).find("expected a seed"), std::string::npos) << message(j);
  j = good;
  j["actions"][0] = "18446744073709551616";
  EXPECT_NE(message(j).find("at most 18446744073709551615"), std::string::npos) << message(j);
  j = good;
  j["log_likelihood"] = -3.5;
  EXPECT_NE(message(j).find("trace.log_likelihood"), std::string::npos) << message(j);
  j = good;
  j["log_likelihoods"] = {-1.0};
  EXPECT_NE(message(j).find("one per action"), std::string::npos) << message(j);
  j = good;
  j["proposals"] = {{{"mean", {0.0}}, {"stddev", {1.0}}}, {{"mean", {0.0, 1.0}}, {"stddev", {1.0, 1.0}}}};
  EXPECT_NE(message(j).find("every proposal"), std::string::npos) << message(j);
  j = good;
  j["proposals"] = {{{"mean", {0.0}}, {"stddev", {0.0}}}, {{"mean", {0.0}}, {"stddev", {1.0}}}};
  EXPECT_NE(message(j).find("trace.proposals[0].stddev[0]"), std::string::npos) << message(j);
  j = good;
  j["surprise"] = 1;
  EXPECT_NE(message(j).find("surprise"), std::string::npos) << message(j);
  EXPECT_EQ(message(good), "accepted");
}

}  // namespace
}  // namespace mldm::ast
