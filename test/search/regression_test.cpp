// The regression suite's checks (search/regression.h): a case expecting failure holds exactly
// when it reproduces; a case expecting pass holds when its replay ends without a failure, and
// not when it still fails; the expectation round-trips through the case file and bad values are
// rejected naming the field; suite names are stable and readable; duplicates are recognized by
// what they replay; the suite's files are listed in order.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ast/solver.h"
#include "search/case.h"
#include "search/configuration.h"
#include "search/regression.h"
#include "sim/input.h"
#include "sim/scenario.h"

namespace mldm::search {
namespace {

SystemSpec Walk1dSpec(double threshold = 10.0) {
  ast::Walk1dParams params;
  params.threshold = threshold;
  SystemSpec spec;
  spec.kind = "walk1d";
  spec.configuration = Walk1dConfigurationJson(params);
  return spec;
}

// The most likely failure an MCTS search finds, as `stress` writes it.
Case FindCase(const SystemSpec& spec, const ast::Budget& budget, std::uint64_t seed = 3) {
  ast::SolverConfig config;
  config.seed = seed;
  config.budget = budget;
  config.top_k = 3;
  std::unique_ptr<System> system = MakeSystem(spec, "test");
  const ast::SolverResult result = ast::MakeSolver("mcts", config)->Solve(*system);
  if (result.failures.empty()) {
    ADD_FAILURE() << "the search found no failure";
    return Case{};
  }
  Case c = CaseFromTrace(*system, spec, result.failures.front());
  c.solver_seed = seed;
  return c;
}

ExpectationCheck Check(const Case& c) {
  std::unique_ptr<System> system = MakeCaseSystem(c, "case.json");
  return CheckExpectation(*system, c);
}

TEST(Regression, AFailureCaseHoldsExactlyWhenItReproduces) {
  Case c = FindCase(Walk1dSpec(), {3000, 0, 0.0});
  c.expect = "failure";
  const ExpectationCheck ok = Check(c);
  EXPECT_TRUE(ok.holds) << ok.reason;
  EXPECT_EQ(ok.now, "reproduces");
  EXPECT_NE(ok.reason.find(FingerprintHex(c.fingerprint)), std::string::npos) << ok.reason;

  // One action changed: the walk no longer crosses, or crosses elsewhere.
  Case tampered = c;
  tampered.trace.actions.front() ^= 0x5555;
  const ExpectationCheck bad = Check(tampered);
  EXPECT_FALSE(bad.holds);
  EXPECT_FALSE(bad.replay.Reproduced());
  EXPECT_NE(bad.reason.find("to reproduce"), std::string::npos) << bad.reason;
  EXPECT_EQ(bad.reason.find('\n'), std::string::npos) << bad.reason;

  // The recorded fingerprint alone changed: the same crossing, another trajectory.
  Case other = c;
  other.fingerprint ^= 1;
  const ExpectationCheck fp = Check(other);
  EXPECT_FALSE(fp.holds);
  EXPECT_EQ(fp.now, ReplayOutcomeText(c, fp.replay) + ", another trajectory");
  EXPECT_NE(fp.reason.find("fingerprint: expected " + FingerprintHex(other.fingerprint)), std::string::npos) << fp.reason;
}

TEST(Regression, APassCaseHoldsWhenTheReplayEndsWithoutAFailure) {
  Case c = FindCase(Walk1dSpec(), {3000, 0, 0.0});
  c.expect = "pass";
  // Unchanged, it still fails: the expectation does not hold.
  const ExpectationCheck still = Check(c);
  EXPECT_FALSE(still.holds);
  EXPECT_NE(still.reason.find("still fails"), std::string::npos) << still.reason;
  EXPECT_NE(still.reason.find("exactly as recorded"), std::string::npos) << still.reason;

  // "Fixed": a higher threshold that the recorded walk (|x| about 10.3 at its end) never reaches.
  Case fixed = c;
  fixed.system = Walk1dSpec(20.0);
  const ExpectationCheck pass = Check(fixed);
  EXPECT_TRUE(pass.holds) << pass.reason;
  EXPECT_FALSE(pass.replay.trace.event);
  EXPECT_EQ(pass.now, "no failure in " + std::to_string(c.trace.actions.size()) + " steps");
  EXPECT_NE(pass.reason.find("passes"), std::string::npos) << pass.reason;

  // The same "fix" read as expecting failure: it does not reproduce.
  fixed.expect = "failure";
  EXPECT_FALSE(Check(fixed).holds);

  Case none = c;
  none.expect.clear();
  EXPECT_THROW(Check(none), std::invalid_argument);
}

TEST(Regression, TheExpectationRoundTripsAndBadValuesAreRejected) {
  Case c = FindCase(Walk1dSpec(), {3000, 0, 0.0});
  EXPECT_FALSE(CaseToJson(c).contains("regression"));  // a plain case has none
  EXPECT_TRUE(ParseCase(CaseToJson(c), "case.json").expect.empty());
  for (const std::string expect : {"failure", "pass"}) {
    c.expect = expect;
    const nlohmann::json doc = CaseToJson(c);
    EXPECT_EQ(doc["regression"]["expect"], expect);
    EXPECT_EQ(ParseCase(doc, "case.json").expect, expect);
  }
  const nlohmann::json good = CaseToJson(c);
  const std::vector<std::pair<nlohmann::json, std::string>> bads = {
      {{{"expect", "maybe"}}, "'regression.expect' = \"maybe\""},
      {{{"expect", 1}}, "'regression.expect'"},
      {{{"expect", "pass"}, {"note", "x"}}, "'regression.note'"},
      {nlohmann::json::object(), "'regression.expect'"},
      {"pass", "'regression'"},
  };
  for (const auto& [value, field] : bads) {
    nlohmann::json doc = good;
    doc["regression"] = value;
    try {
      ParseCase(doc, "bad.json");
      ADD_FAILURE() << value.dump() << " accepted";
    } catch (const sim::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find(field), std::string::npos) << msg;
    }
  }
}

TEST(Regression, NamesAreStableAndReadable) {
  Case w;
  w.system = Walk1dSpec();
  w.trace.event = true;
  w.trace.event_kind = "crossing";
  w.fingerprint = 0x0d42b1d8a11d5b85ULL;
  EXPECT_EQ(RegressionFileName(w), "walk1d-crossing-0d42b1d8a11d5b85.json");

  Case r;
  r.system.kind = "robot";
  r.system.planner = "hfe";
  r.system.scenario = sim::LoadScenario("maze:3").source;
  r.trace.event = true;
  r.trace.event_kind = "stuck";
  r.fingerprint = 0xabcULL;
  EXPECT_EQ(RegressionFileName(r), "maze_3-hfe-stuck-0000000000000abc.json");
  r.system.scenario = sim::LoadScenario("cave").source;
  EXPECT_EQ(RegressionFileName(r), "cave-hfe-stuck-0000000000000abc.json");
  r.system.scenario = {{"format", "mldm-ast/scenario@1"}, {"name", "fenced hall"}};
  EXPECT_EQ(RegressionFileName(r), "fenced_hall-hfe-stuck-0000000000000abc.json");
}

TEST(Regression, DuplicatesAreTheSameInputsWhateverTheirOutcomeOrExpectation) {
  const Case c = FindCase(Walk1dSpec(), {3000, 0, 0.0});
  Case same = c;
  same.expect = "pass";
  same.solver = "random";
  same.rank = 4;
  same.fingerprint ^= 1;
  same.trace.log_likelihood = 0.0;
  EXPECT_TRUE(SameReplayInputs(c, same));
  Case other = c;
  other.trace.actions.back() ^= 1;
  EXPECT_FALSE(SameReplayInputs(c, other));
  other = c;
  other.trace.reset_seed ^= 1;
  EXPECT_FALSE(SameReplayInputs(c, other));
  other = c;
  other.system = Walk1dSpec(11.0);
  EXPECT_FALSE(SameReplayInputs(c, other));
}

TEST(Regression, TheSuiteIsItsJsonFilesInOrder) {
  const auto dir = std::filesystem::temp_directory_path() / ("mldm-regression-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "sub.json");
  for (const char* name : {"b.json", "a.json", "notes.md", "c.json.tmp.1"}) std::ofstream(dir / name) << "{}";
  const std::vector<std::string> files = RegressionFiles(dir.string());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "a.json");
  EXPECT_EQ(std::filesystem::path(files[1]).filename(), "b.json");
  EXPECT_THROW(RegressionFiles((dir / "none").string()), sim::InputError);
  EXPECT_THROW(RegressionFiles((dir / "a.json").string()), sim::InputError);
  std::filesystem::remove_all(dir);
}

// A robot case: a stuck case of a short search in a generated maze reproduces; with a stuck
// window longer than its episode (a "fix") it passes.
TEST(Regression, RobotCaseFailureAndPass) {
  Configuration config;
  config.Load("", {"stress.horizon_s=30", "stress.stuck_window_s=3"});
  const SystemSpec spec = RobotSpecOf(sim::LoadScenario("maze:3").source, config);
  Case c = FindCase(spec, {12, 0, 0.0}, 1);
  ASSERT_EQ(c.trace.event_kind, "stuck");
  c.expect = "failure";
  const ExpectationCheck ok = Check(c);
  EXPECT_TRUE(ok.holds) << ok.reason;
  EXPECT_NE(ok.reason.find("stuck at step " + std::to_string(c.trace.actions.size()) + " (t = "), std::string::npos) << ok.reason;

  Case fixed = c;
  fixed.expect = "pass";
  fixed.system.configuration["stress"]["stuck_window_s"] = 100.0;
  const ExpectationCheck pass = Check(fixed);
  EXPECT_TRUE(pass.holds) << pass.reason;
  c.expect = "pass";
  const ExpectationCheck still = Check(c);
  EXPECT_FALSE(still.holds);
  EXPECT_NE(still.reason.find("still fails: stuck"), std::string::npos) << still.reason;
}

}  // namespace
}  // namespace mldm::search
