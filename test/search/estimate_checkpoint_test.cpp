// Estimate checkpoints (search/estimate_checkpoint.h): what is written is read back the same,
// a resumed estimate from the file is the straight one, and every kind of damage to the file is
// an InputError naming it.
#include "search/estimate_checkpoint.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "ast/walk1d.h"
#include "search/system_factory.h"
#include "sim/input.h"

namespace mldm::search {
namespace {

using ast::Estimate;
using ast::EstimateConfig;
using ast::EstimateFailureProbability;
using ast::EstimateHooks;
using ast::EstimateJournal;
using ast::SimulationFactory;

class EstimateCheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("mldm-estimate-ck-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  static SystemSpec Walk() {
    SystemSpec s;
    s.kind = "walk1d";
    ast::Walk1dParams p;
    p.threshold = 8;
    p.horizon = 20;
    s.configuration = Walk1dConfigurationJson(p);
    return s;
  }
  static SimulationFactory FactoryOf(const SystemSpec& spec) {
    auto f = std::make_shared<const SystemFactory>(spec, "test");
    return [f]() -> std::unique_ptr<ast::Simulation> { return f->Make(); };
  }
  // A checkpoint of a finished estimate with `method`.
  static EstimateCheckpoint Finished(const std::string& method, Estimate* out = nullptr) {
    EstimateCheckpoint c;
    c.systems = {Walk()};
    c.label = "walk1d";
    c.config.method = method;
    c.config.budget.sim_steps = 20000;
    c.config.threads = 2;
    c.config.reset_seed = 7;
    EstimateHooks h;
    h.journal = &c.journal;
    const Estimate e = EstimateFailureProbability(FactoryOf(c.systems.front()), c.config, h);
    if (out) *out = e;
    c.complete = true;
    c.elapsed_s = 1.5;
    return c;
  }
  std::vector<std::string> Lines(const std::string& path) const {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
  void WriteLines(const std::string& path, const std::vector<std::string>& lines) const {
    std::ofstream out(path);
    for (const auto& l : lines) out << l << '\n';
  }
  std::string ErrorOf(const std::string& path) const {
    try {
      const EstimateCheckpoint c = ReadEstimateCheckpoint(path);
      EstimateConfig config = c.config;
      config.threads = 2;
      EstimateHooks h;
      EstimateJournal j = c.journal;
      h.journal = &j;
      EstimateFailureProbability(FactoryOf(c.systems.front()), config, h);
    } catch (const sim::InputError& e) {
      return e.what();
    }
    return "no error";
  }
  std::filesystem::path dir_;
};

TEST_F(EstimateCheckpointTest, WhatIsWrittenIsReadBackAndResumesToTheSameEstimate) {
  for (const std::string m : {"mc", "is", "ams"}) {
    Estimate straight;
    const EstimateCheckpoint c = Finished(m, &straight);
    const std::string path = Path(m + ".jsonl");
    WriteEstimateCheckpoint(path, c);
    const EstimateCheckpoint r = ReadEstimateCheckpoint(path);
    EXPECT_EQ(r.label, c.label);
    EXPECT_EQ(r.systems.size(), 1u);
    EXPECT_EQ(r.systems.front().configuration, c.systems.front().configuration);
    EXPECT_EQ(EstimateConfigToJson(r.config), EstimateConfigToJson(c.config));
    EXPECT_EQ(r.config.reset_seed, std::optional<std::uint64_t>(7));
    EXPECT_TRUE(r.complete);
    EXPECT_EQ(r.elapsed_s, 1.5);
    ASSERT_EQ(r.journal.stages.size(), c.journal.stages.size());
    for (std::size_t s = 0; s < c.journal.stages.size(); ++s) {
      EXPECT_EQ(r.journal.stages[s].first, c.journal.stages[s].first);
      EXPECT_EQ(r.journal.stages[s].records, c.journal.stages[s].records);
    }
    // Far more records than a line holds: the journal is spread over several lines.
    if (m == "mc") {
      EXPECT_GT(Lines(path).size(), 2u);
    }
    EstimateJournal j = r.journal;
    EstimateHooks h;
    h.journal = &j;
    EstimateConfig config = r.config;
    config.threads = 1;
    const Estimate again = EstimateFailureProbability(FactoryOf(r.systems.front()), config, h);
    EXPECT_EQ(again.p, straight.p) << m;
    EXPECT_EQ(again.ci_high, straight.ci_high) << m;
    EXPECT_EQ(again.sim_steps, straight.sim_steps) << m;
    EXPECT_EQ(j.Records(), c.journal.Records()) << m << ": a finished journal runs nothing";
  }
}

TEST_F(EstimateCheckpointTest, DamageIsAnInputErrorNamingTheFileAndField) {
  const std::string good = Path("good.jsonl");
  WriteEstimateCheckpoint(good, Finished("mc"));
  const std::vector<std::string> lines = Lines(good);
  ASSERT_GT(lines.size(), 2u);
  auto with = [&](std::vector<std::string> l) {
    const std::string p = Path("bad.jsonl");
    WriteLines(p, l);
    return ErrorOf(p);
  };
  auto replaced = [&](std::size_t line, const std::string& from, const std::string& to) {
    std::vector<std::string> l = lines;
    const auto at = l[line].find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) l[line].replace(at, from.size(), to);
    return with(l);
  };
  EXPECT_EQ(ErrorOf(good), "no error");
  // A line lost (a file cut short): the header's record count says so.
  std::vector<std::string> cut(lines.begin(), lines.end() - 1);
  EXPECT_NE(with(cut).find("records"), std::string::npos);
  EXPECT_NE(with({}).find("not an estimate checkpoint"), std::string::npos);
  EXPECT_NE(replaced(0, "mldm-ast/estimate-checkpoint@2", "mldm-ast/estimate-checkpoint@9").find("format"), std::string::npos);
  EXPECT_NE(replaced(0, "mldm-ast/estimate-checkpoint@2", "mldm-ast/estimate-checkpoint@1").find("older mldm-ast"), std::string::npos);
  EXPECT_NE(replaced(0, "\"method\":\"mc\"", "\"method\":\"magic\"").find("method"), std::string::npos);
  EXPECT_NE(replaced(0, "\"sim_steps\":20000", "\"sim_steps\":-3").find("budget.sim_steps"), std::string::npos);
  EXPECT_NE(replaced(0, "\"threshold\":8.0", "\"threshold\":\"x\"").find("threshold"), std::string::npos);
  EXPECT_NE(replaced(0, "\"exact\":false", "\"exact\":1").find("exact"), std::string::npos);
  EXPECT_NE(replaced(1, "\"stage\":0", "\"stage\":3").find("stage"), std::string::npos);
  EXPECT_NE(replaced(1, "\"first\":0", "\"first\":1").find("first"), std::string::npos);
  EXPECT_NE(replaced(1, "\"records\":\"", "\"records\":\"*").find("base64"), std::string::npos);
  // Two lines swapped: the records do not continue where the stage's last line ended.
  std::vector<std::string> swapped = lines;
  std::swap(swapped[1], swapped[2]);
  EXPECT_NE(with(swapped).find("continue"), std::string::npos);
  // Text that is not JSON.
  std::vector<std::string> garbled = lines;
  garbled[1] = garbled[1].substr(0, garbled[1].size() / 2);
  EXPECT_NE(with(garbled).find("bad.jsonl:2"), std::string::npos);
  // Valid base64 of a record that is not an episode of this estimate.
  std::vector<std::string> foreign = lines;
  const auto at = foreign[1].find("\"records\":\"") + 11;
  // One record of 8 bytes (a length of 8, then 0x7f bytes): "CAAAAAAAAAB/f39/f39/fw==".
  foreign[1] = foreign[1].substr(0, at) + "CAAAAAAAAAB/f39/f39/fw==" + foreign[1].substr(foreign[1].find('"', at));
  const std::string e = with(foreign);
  EXPECT_TRUE(e.find("records") != std::string::npos || e.find("does not decode") != std::string::npos) << e;
  EXPECT_NE(ErrorOf(Path("missing.jsonl")).find("missing.jsonl"), std::string::npos);
}

}  // namespace
}  // namespace mldm::search
