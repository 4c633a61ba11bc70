// Case files and replay: the Walk1dSystem's fingerprint and event, a case's round trip through
// its JSON and through a file, bad fields rejected with the field named, a case replaying
// exactly, a tampered one reported with what differs, and the same search giving the same
// cases; on walk1d, and on the robot in a generated maze.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ast/solver.h"
#include "search/case.h"
#include "search/configuration.h"
#include "search/robot_system.h"
#include "search/walk1d_system.h"
#include "sim/scenario.h"
#include "sim/input.h"

namespace mldm::search {
namespace {

SystemSpec Walk1dSpec(const ast::Walk1dParams& params = {}) {
  SystemSpec spec;
  spec.kind = "walk1d";
  spec.configuration = Walk1dConfigurationJson(params);
  return spec;
}

// The cases a search finds, as the stress command makes them.
std::vector<Case> FindCases(const std::string& solver, std::uint64_t seed, const SystemSpec& spec = Walk1dSpec(),
                            const ast::Budget& budget = {0, 5000, 0.0}) {
  ast::SolverConfig config;
  config.seed = seed;
  config.budget = budget;
  config.top_k = 5;
  std::unique_ptr<System> system = MakeSystem(spec, "test");
  const ast::SolverResult result = ast::MakeSolver(solver, config)->Solve(*system);
  std::vector<Case> cases;
  for (std::size_t i = 0; i < result.failures.size(); ++i) {
    Case c = CaseFromTrace(*system, spec, result.failures[i]);
    c.solver = solver;
    c.solver_seed = seed;
    c.rank = static_cast<int>(i + 1);
    cases.push_back(std::move(c));
  }
  return cases;
}

void ExpectSameCase(const Case& a, const Case& b) {
  EXPECT_EQ(a.system.kind, b.system.kind);
  EXPECT_EQ(a.system.configuration, b.system.configuration);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_EQ(a.solver_seed, b.solver_seed);
  EXPECT_EQ(a.rank, b.rank);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_EQ(a.event, b.event);
  EXPECT_EQ(a.fingerprint, b.fingerprint);
}

TEST(Walk1dSystem, FingerprintAndEventFollowTheWalkAndSurviveSaveRestore) {
  Walk1dSystem a, b;
  a.Reset(1);
  b.Reset(1);
  EXPECT_EQ(a.TrajectoryFingerprint(), b.TrajectoryFingerprint());
  EXPECT_EQ(a.Kind(), "walk1d");
  for (std::uint64_t s = 1; s <= 5; ++s) {
    a.Step(s);
    b.Step(s);
  }
  EXPECT_EQ(a.TrajectoryFingerprint(), b.TrajectoryFingerprint());
  const auto snapshot = a.Save();
  const std::uint64_t at_five = a.TrajectoryFingerprint();
  a.Step(100);
  b.Step(101);
  EXPECT_NE(a.TrajectoryFingerprint(), b.TrajectoryFingerprint());
  a.Restore(*snapshot);
  EXPECT_EQ(a.TrajectoryFingerprint(), at_five);
  EXPECT_EQ(a.t(), 5);
  a.Step(101);
  EXPECT_EQ(a.TrajectoryFingerprint(), b.TrajectoryFingerprint());
  EXPECT_EQ(a.x(), b.x());
  EXPECT_FALSE(a.Event().happened);

  // A walk that must cross at its first step: the event is that step and that value.
  ast::Walk1dParams p;
  p.threshold = 1e-6;
  Walk1dSystem c(p);
  c.Reset(0);
  const ast::StepResult r = c.Step(7);
  ASSERT_TRUE(r.event);
  const EventInfo e = c.Event();
  EXPECT_TRUE(e.happened);
  EXPECT_EQ(e.kind, "crossing");
  EXPECT_EQ(e.time_s, 1.0);
  EXPECT_EQ(e.x, c.x());
  EXPECT_EQ(e.y, 0.0);
  const auto after = c.Save();
  c.Reset(0);
  EXPECT_FALSE(c.Event().happened);
  c.Restore(*after);
  EXPECT_EQ(c.Event(), e);
}

TEST(Walk1dSystem, StepsExactlyAsTheWalkItWraps) {
  ast::Walk1d walk;
  Walk1dSystem system;
  walk.Reset(3);
  system.Reset(3);
  for (std::uint64_t s = 10; s < 40; ++s) {
    const ast::StepResult a = walk.Step(s), b = system.Step(s);
    EXPECT_EQ(a.log_likelihood, b.log_likelihood);
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_EQ(walk.x(), system.x());
    if (a.done) break;
  }
}

TEST(Case, JsonAndFileRoundTrip) {
  const std::vector<Case> cases = FindCases("mcts", 1);
  ASSERT_FALSE(cases.empty());
  const auto dir = std::filesystem::temp_directory_path() / "mldm-case-test";
  std::filesystem::create_directories(dir);
  for (const Case& c : cases) {
    const nlohmann::json doc = CaseToJson(c);
    EXPECT_EQ(doc["format"], kCaseFormat);
    EXPECT_TRUE(doc["actions"][0].is_string());  // seeds as strings: exact beyond 2^53
    ExpectSameCase(ParseCase(doc, "memory"), c);
    const std::string path = (dir / "case.json").string();
    WriteCase(path, c);
    ExpectSameCase(ReadCase(path), c);
  }
  std::filesystem::remove_all(dir);
}

TEST(Case, CrossEntropyCasesKeepTheirProposalsAndReplay) {
  const std::vector<Case> cases = FindCases("cem", 2);
  ASSERT_FALSE(cases.empty());
  const Case& c = cases.front();
  ASSERT_EQ(c.trace.proposals.size(), c.trace.actions.size());
  const Case back = ParseCase(CaseToJson(c), "memory");
  ExpectSameCase(back, c);
  std::unique_ptr<System> system = MakeCaseSystem(back, "memory");
  EXPECT_TRUE(ReplayCase(*system, back).Reproduced());
}

TEST(Case, SeedsAsDecimalOrHexStrings) {
  EXPECT_EQ(ParseSeedText("0", "f", "s"), 0u);
  EXPECT_EQ(ParseSeedText("18446744073709551615", "f", "s"), UINT64_MAX);
  EXPECT_EQ(ParseSeedText("0xFFFFFFFFFFFFFFFF", "f", "s"), UINT64_MAX);
  EXPECT_EQ(ParseSeedText("0x10", "f", "s"), 16u);
  EXPECT_EQ(ParseSeedText(SeedText(9007199254740993ULL), "f", "s"), 9007199254740993ULL);  // 2^53 + 1
  for (const char* bad : {"", "-1", "1.5", "18446744073709551616", "0x", "0x1g", "0x10000000000000000", "12 ", "1e3"})
    EXPECT_THROW(ParseSeedText(bad, "f", "s"), sim::InputError) << bad;
}

// Each mutation of a good case document must be rejected with one line naming the file and
// the field.
TEST(Case, BadFieldsAreRejectedNamingTheField) {
  const nlohmann::json good = CaseToJson(FindCases("mcts", 1).front());
  struct Bad {
    std::string pointer;     // the field to change ("" at the root: erase `erase`)
    nlohmann::json value;
    std::string field;       // what the message must name
  };
  const std::vector<Bad> bads = {
      {"/format", "mldm-ast/case@2", "'format'"},
      {"/system", "boat", "'system'"},
      {"/reset_seed", 3, "'reset_seed'"},
      {"/actions/0", 12345, "'actions[0]'"},
      {"/actions/1", "12x", "'actions[1]'"},
      {"/actions/0", "18446744073709551616", "'actions[0]'"},
      {"/actions", nlohmann::json::array(), "'actions'"},
      {"/outcome/step", 1000, "'outcome.step'"},
      {"/outcome/event", "", "'outcome.event'"},
      {"/outcome/time_s", "soon", "'outcome.time_s'"},
      {"/outcome/log_likelihoods", nlohmann::json::array({-1.0}), "'outcome.log_likelihoods'"},
      {"/outcome/log_likelihood", 1.5, "'outcome.log_likelihood'"},
      {"/outcome/distance", -1.0, "'outcome.distance'"},
      {"/outcome/speed", 3, "'outcome.speed'"},
      {"/fingerprint", "xyz", "'fingerprint'"},
      {"/fingerprint", "0123456789abcdeg", "'fingerprint'"},
      {"/configuration/threshold", -1.0, "'threshold'"},
      {"/configuration/height", 3, "'height'"},
      {"/configuration/start", 20.0, "'start'"},  // |start| >= threshold
      {"/found_by/solver", "dfs", "'found_by.solver'"},
      {"/found_by/seed", 1, "'found_by.seed'"},
      {"/found_by/rank", 0, "'found_by.rank'"},
      {"/found_by/parameters/mcts/c", -5.0, "'mcts.c'"},
      {"/scenario", "cave", "'scenario'"},
      {"/planner", "mldm", "'planner'"},
      {"/proposals", nlohmann::json::array({{{"mean", {0.0}}, {"stddev", {1.0}}}}), "'proposals'"},
      {"/colour", "red", "'colour'"},
  };
  for (const Bad& b : bads) {
    nlohmann::json doc = good;
    doc[nlohmann::json::json_pointer(b.pointer)] = b.value;
    try {
      ParseCase(doc, "bad.json");
      ADD_FAILURE() << b.pointer << " = " << b.value.dump() << " accepted";
    } catch (const sim::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find(b.field), std::string::npos) << b.pointer << ": " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
  for (const char* required : {"format", "system", "configuration", "found_by", "reset_seed", "actions", "outcome", "fingerprint"}) {
    nlohmann::json doc = good;
    doc.erase(required);
    EXPECT_THROW(ParseCase(doc, "bad.json"), sim::InputError) << required;
  }
  // Proposals with a zero deviation, or with a dimension the walk does not have.
  nlohmann::json doc = good;
  doc["proposals"] = nlohmann::json::array();
  for (std::size_t i = 0; i < good["actions"].size(); ++i) doc["proposals"].push_back({{"mean", {0.0}}, {"stddev", {0.0}}});
  EXPECT_THROW(ParseCase(doc, "bad.json"), sim::InputError);
  for (auto& p : doc["proposals"]) p = {{"mean", {0.0, 0.0}}, {"stddev", {1.0, 1.0}}};
  const Case two_dims = ParseCase(doc, "bad.json");
  EXPECT_THROW(MakeCaseSystem(two_dims, "bad.json"), sim::InputError);
  // An event kind the system does not have.
  doc = good;
  doc["outcome"]["event"] = "collision";
  EXPECT_THROW(MakeCaseSystem(ParseCase(doc, "bad.json"), "bad.json"), sim::InputError);
  EXPECT_THROW(ReadCase("/nonexistent/case.json"), sim::InputError);
}

TEST(Case, ACaseWrittenByThisBuildReplays) {
  for (const std::string solver : {"mcts", "random", "cem"}) {
    for (const Case& written : FindCases(solver, 3)) {
      const Case c = ParseCase(CaseToJson(written), "memory");
      std::unique_ptr<System> system = MakeCaseSystem(c, "memory");
      const ReplayReport r = ReplayCase(*system, c);
      EXPECT_TRUE(r.Reproduced()) << solver << ": " << (r.differences.empty() ? "" : r.differences.front());
      EXPECT_EQ(r.fingerprint, c.fingerprint);
      EXPECT_EQ(r.event, c.event);
    }
  }
}

TEST(Case, ATamperedCaseIsReportedAsNotReproducing) {
  const Case good = FindCases("mcts", 4).front();
  Case tampered = good;
  tampered.trace.actions[0] ^= 1;  // one action changed
  std::unique_ptr<System> system = MakeCaseSystem(tampered, "memory");
  const ReplayReport r = ReplayCase(*system, tampered);
  EXPECT_FALSE(r.Reproduced());
  bool names_likelihood = false, names_fingerprint = false;
  for (const auto& d : r.differences) {
    names_likelihood = names_likelihood || d.rfind("outcome.log_likelihoods[0]: expected ", 0) == 0;
    names_fingerprint = names_fingerprint || d.rfind("fingerprint: expected " + FingerprintHex(good.fingerprint), 0) == 0;
  }
  EXPECT_TRUE(names_likelihood);
  EXPECT_TRUE(names_fingerprint);

  // Only the recorded fingerprint changed: the outcome matches, the fingerprint does not.
  Case other = good;
  other.fingerprint ^= 1;
  const ReplayReport f = ReplayCase(*system, other);
  ASSERT_EQ(f.differences.size(), 1u);
  EXPECT_EQ(f.differences[0].rfind("fingerprint:", 0), 0u);
  // Only the recorded place changed.
  Case moved = good;
  moved.event.x += 0.5;
  const ReplayReport m = ReplayCase(*system, moved);
  ASSERT_EQ(m.differences.size(), 1u);
  EXPECT_EQ(m.differences[0].rfind("outcome.x:", 0), 0u);
}

TEST(Case, TheSameSearchGivesTheSameCases) {
  for (const std::string solver : {"mcts", "random", "cem"}) {
    const std::vector<Case> a = FindCases(solver, 5), b = FindCases(solver, 5), c = FindCases(solver, 6);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(CaseToJson(a[i]).dump(), CaseToJson(b[i]).dump()) << solver;
    ASSERT_FALSE(c.empty());
    EXPECT_NE(CaseToJson(a.front()).dump(), CaseToJson(c.front()).dump()) << solver;
  }
}

TEST(SolverMonitor, SeesEveryIterationAndStopsTheSearch) {
  for (const std::string solver : {"mcts", "random", "cem"}) {
    ast::SolverConfig config;
    config.budget = {100000, 0, 0.0};
    std::int64_t calls = 0;
    config.monitor = [&](const ast::Stats& s) {
      ++calls;
      return s.iterations < 25;
    };
    Walk1dSystem walk;
    const ast::SolverResult r = ast::MakeSolver(solver, config)->Solve(walk);
    EXPECT_EQ(r.stats.iterations, 25) << solver;
    EXPECT_EQ(calls, 26) << solver;
  }
}

// The robot in a generated maze (its scenario kept in the generator form), with short episodes
// and a short stuck window so that a few MCTS iterations find failures.
SystemSpec RobotSpec() {
  Configuration config;
  config.Load("", {"stress.horizon_s=30", "stress.stuck_window_s=3"});
  return RobotSpecOf(sim::LoadScenario("maze:3").source, config);
}

std::vector<Case> FindRobotCases(std::uint64_t seed) { return FindCases("mcts", seed, RobotSpec(), {12, 0, 0.0}); }

TEST(RobotCase, FoundCasesRoundTripReplayAndTheSameSearchFindsTheSame) {
  const std::vector<Case> cases = FindRobotCases(1);
  ASSERT_FALSE(cases.empty());
  const std::vector<Case> again = FindRobotCases(1);
  ASSERT_EQ(again.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(CaseToJson(cases[i]).dump(), CaseToJson(again[i]).dump());

  const Case& best = cases.front();
  EXPECT_EQ(CaseToJson(best)["scenario"]["generator"]["family"], "maze");
  EXPECT_GT(best.event.time_s, 0.0);
  const Case back = ParseCase(CaseToJson(best), "robot.json");
  ExpectSameCase(back, best);
  EXPECT_EQ(back.system.scenario, best.system.scenario);
  EXPECT_EQ(back.system.planner, "mldm");
  std::unique_ptr<System> system = MakeCaseSystem(back, "robot.json");
  EXPECT_EQ(system->Kind(), "robot");
  const ReplayReport r = ReplayCase(*system, back);
  EXPECT_TRUE(r.Reproduced()) << (r.differences.empty() ? "" : r.differences.front());

  // One action changed: not reproduced, and the fingerprint says so.
  Case tampered = back;
  tampered.trace.actions[tampered.trace.actions.size() / 2] ^= 1;
  const ReplayReport t = ReplayCase(*system, tampered);
  EXPECT_FALSE(t.Reproduced());
  EXPECT_NE(t.fingerprint, back.fingerprint);
}

TEST(RobotCase, BadRobotFieldsAreRejected) {
  Case c;
  c.system = RobotSpec();
  c.trace.actions = {1, 2};
  c.trace.log_likelihoods = {-1.0, -2.0};
  c.trace.log_likelihood = -3.0;
  c.trace.event = true;
  c.trace.event_kind = "collision";
  c.event = {true, "collision", 2.0, 1.0, 1.0};
  const nlohmann::json good = CaseToJson(c);
  EXPECT_NO_THROW(ParseCase(good, "robot.json"));
  const std::vector<std::pair<std::string, nlohmann::json>> bads = {
      {"/planner", "rrt"},
      {"/planner", "hcp"},  // the configuration says mldm
      {"/scenario/generator/family", "volcano"},
      {"/configuration/stress/horizon_s", -1.0},
      {"/configuration/planner/mldm/j_mux", 3},
  };
  for (const auto& [pointer, value] : bads) {
    nlohmann::json doc = good;
    doc[nlohmann::json::json_pointer(pointer)] = value;
    EXPECT_THROW(ParseCase(doc, "robot.json"), sim::InputError) << pointer;
  }
  nlohmann::json doc = good;
  doc.erase("scenario");
  EXPECT_THROW(ParseCase(doc, "robot.json"), sim::InputError);
  doc = good;
  doc["outcome"]["event"] = "crossing";
  EXPECT_THROW(MakeCaseSystem(ParseCase(doc, "robot.json"), "robot.json"), sim::InputError);
}

}  // namespace
}  // namespace mldm::search
