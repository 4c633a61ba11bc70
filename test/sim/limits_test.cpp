// The limits every reader states (docs/RELIABILITY.md, "Limits"): past each, one InputError
// naming the file, the field and the value, before the input can exhaust memory or time.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/robot_map.h"
#include "search/case.h"
#include "search/system_factory.h"
#include "sim/config.h"
#include "sim/episode_log.h"
#include "sim/input.h"
#include "sim/params.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace mldm {
namespace {

using ::testing::HasSubstr;

// The message of the InputError that `f` throws ("" and a test failure if it throws none).
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const sim::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

std::filesystem::path Scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mldm-limits-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

nlohmann::json Room(double size_m) {
  return {{"format", sim::kScenarioFormat},
          {"name", "room"},
          {"bounds", {{"min", {0.0, 0.0}}, {"max", {size_m, size_m}}}},
          {"start", {{"x", 1.0}, {"y", 1.0}, {"theta", 0.0}}}};
}

TEST(Limits, JsonNestedTooDeepIsRejectedBeforeTheParserRecurses) {
  const std::string ok = std::string(sim::kMaxJsonDepth, '[') + std::string(sim::kMaxJsonDepth, ']');
  EXPECT_NO_THROW(sim::ParseJsonText(ok, "ok.json"));
  const std::string one_more = "{\"a\":" + ok + "}";
  EXPECT_THAT(InputErrorOf([&] { sim::ParseJsonText(one_more, "more.json"); }), HasSubstr("nested deeper"));
  // Brackets inside strings are text, escaped quotes included.
  const std::string brackets = std::string(1000, '[');
  EXPECT_EQ(sim::ParseJsonText("[\"" + brackets + "\", \"\\\"" + brackets + "\"]", "s.json").at(1).get<std::string>(), "\"" + brackets);
  // A million levels would overflow the stack of a recursive parser.
  const std::string deep = std::string(1000000, '[') + std::string(1000000, ']');
  const std::string m = InputErrorOf([&] { sim::ParseJsonText(deep, "deep.json"); });
  EXPECT_THAT(m, HasSubstr("deep.json"));
  EXPECT_THAT(m, HasSubstr("nested deeper than the limit of 128"));
}

TEST(Limits, JsonFilesOverTheSizeLimitAreRejectedUnread) {
  const auto dir = Scratch("size");
  const std::string path = (dir / "huge.json").string();
  std::ofstream(path) << "{}";
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(sim::kMaxJsonFileBytes) + 1);  // sparse: not written
  const std::string m = InputErrorOf([&] { sim::ReadJsonFile(path); });
  EXPECT_THAT(m, HasSubstr("huge.json"));
  EXPECT_THAT(m, HasSubstr(std::to_string(sim::kMaxJsonFileBytes + 1) + " bytes"));
  EXPECT_THAT(m, HasSubstr("larger than the limit"));
  // The same for text already in memory, and for episode logs at their own limit.
  EXPECT_THAT(InputErrorOf([&] { sim::ParseJsonText(std::string(sim::kMaxJsonFileBytes + 1, ' '), "text"); }),
              HasSubstr("larger than the limit"));
  const std::string log = (dir / "huge.jsonl").string();
  std::ofstream(log) << "\n";
  std::filesystem::resize_file(log, static_cast<std::uintmax_t>(sim::kMaxLogFileBytes) + 1);
  EXPECT_THAT(InputErrorOf([&] { sim::ReadEpisodeLog(log); }), HasSubstr("larger than the limit"));
  std::filesystem::remove_all(dir);
}

TEST(Limits, ATerrainGridOverTheCellLimitNamesItsResolution) {
  nlohmann::json doc = Room(4000.0);
  doc["terrain"] = {{"resolution_m", 0.5}};  // 8000 x 8000 = 64 million cells
  const std::string m = InputErrorOf([&] { sim::ParseScenario(doc, "big.json"); });
  EXPECT_THAT(m, HasSubstr("big.json"));
  EXPECT_THAT(m, HasSubstr("terrain.resolution_m"));
  EXPECT_THAT(m, HasSubstr("0.5"));
  EXPECT_THAT(m, HasSubstr("more than the limit of 25000000"));
  doc["terrain"]["resolution_m"] = 1.0;  // 16 million: within
  EXPECT_NO_THROW(sim::ParseScenario(doc, "big.json"));
}

TEST(Limits, CoverageAndRobotMapGridsOverTheCellLimitNameTheirParameters) {
  nlohmann::json doc = Room(2000.0);
  doc["terrain"] = {{"resolution_m", 1.0}};
  sim::SimParams params;
  params.coverage.resolution_m = 0.25;  // 8000 x 8000
  const std::string m = InputErrorOf([&] { sim::World(sim::ParseScenario(doc, "wide.json"), params); });
  EXPECT_THAT(m, HasSubstr("sim.coverage.resolution_m"));
  EXPECT_THAT(m, HasSubstr("0.25"));
  EXPECT_THAT(m, HasSubstr("coverage cells"));
  planner::MapParams map;
  map.resolution_m = 0.2;  // 10000 x 10000
  const std::string r = InputErrorOf([&] { planner::RobotMap({0, 0}, {2000, 2000}, map); });
  EXPECT_THAT(r, HasSubstr("planner.map.resolution_m"));
  EXPECT_THAT(r, HasSubstr("robot map cells"));
}

TEST(Limits, ScenariosHoldAtMostAHundredThousandShapes) {
  nlohmann::json doc = Room(1000.0);
  doc["terrain"] = {{"resolution_m", 1.0}};
  nlohmann::json obstacles = nlohmann::json::array();
  for (std::size_t i = 0; i <= sim::kMaxScenarioShapes; ++i)
    obstacles.push_back({{"circle", {{"center", {5.0 + static_cast<double>(i % 900), 5.0 + static_cast<double>(i / 900) * 0.5}}, {"radius", 0.1}}}});
  doc["obstacles"] = obstacles;
  const std::string m = InputErrorOf([&] { sim::ParseScenario(doc, "many.json"); });
  EXPECT_THAT(m, HasSubstr("many.json"));
  EXPECT_THAT(m, HasSubstr(std::to_string(sim::kMaxScenarioShapes + 1) + " shapes"));
}

TEST(Limits, ScenariosHoldAtMostAMillionVertices) {
  nlohmann::json doc = Room(4000.0);
  doc["terrain"] = {{"resolution_m", 1.0}};
  // Eleven chains of 100 000 points on circles (6 cm apart): 1.1 million vertices.
  nlohmann::json walls = nlohmann::json::array();
  for (int c = 0; c < 11; ++c) {
    nlohmann::json points = nlohmann::json::array();
    const double r = 1000.0 + 50.0 * c;
    for (int i = 0; i < 100000; ++i) {
      const double a = 6.283185307179586 * i / 100000.0;
      points.push_back({2000.0 + r * std::cos(a), 2000.0 + r * std::sin(a)});
    }
    walls.push_back({{"chain", points}});
  }
  doc["walls"] = walls;
  const std::string m = InputErrorOf([&] { sim::ParseScenario(doc, "dense.json"); });
  EXPECT_THAT(m, HasSubstr("1100000 vertices"));
  EXPECT_THAT(m, HasSubstr("more than the limit of 1000000"));
}

TEST(Limits, CasesHoldAtMostAMillionActions) {
  search::Case c;
  c.system.kind = "walk1d";
  c.system.configuration = search::Walk1dConfigurationJson({});
  c.trace.actions = {1};
  nlohmann::json doc = search::CaseToJson(c);
  nlohmann::json actions = nlohmann::json::array();
  for (std::size_t i = 0; i <= search::kMaxCaseActions; ++i) actions.push_back("1");
  doc["actions"] = std::move(actions);
  const std::string m = InputErrorOf([&] { search::ParseCase(doc, "long.json"); });
  EXPECT_THAT(m, HasSubstr("long.json"));
  EXPECT_THAT(m, HasSubstr("'actions'"));
  EXPECT_THAT(m, HasSubstr("1000001 actions, more than the limit of 1000000"));
}

// Inputs the fuzzers found (test/fuzz/corpus/*/found-*), each once an uncaught exception.
TEST(FuzzFindings, ANumberTooLargeForADoubleIsMalformedJson) {
  const std::string m = InputErrorOf([] { sim::ParseJsonText("{\"format\": 4e400}", "big-number.json"); });
  EXPECT_THAT(m, HasSubstr("big-number.json"));
  EXPECT_THAT(m, HasSubstr("malformed JSON: number overflow"));
  sim::ConfigRegistry registry;
  double x = 1.0;
  registry.Add("x", &x, 0.0, 10.0, "a number");
  EXPECT_THAT(InputErrorOf([&] { registry.Set("x=4e400"); }), HasSubstr("not a number or boolean"));
  EXPECT_THAT(InputErrorOf([&] { registry.Set("x=" + std::string(1000, '[')); }), HasSubstr("not a number or boolean"));
}

TEST(FuzzFindings, TextThatIsNotUtf8IsRejectedWhereItEnters) {
  EXPECT_TRUE(sim::IsUtf8("plain, caf\xc3\xa9, \xe2\x82\xac, \xf0\x9f\x99\x82"));
  for (const std::string bad : {"\x8d", "gau\x8d\x8c", "\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xff"})
    EXPECT_FALSE(sim::IsUtf8(bad)) << nlohmann::json(bad).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  sim::ConfigRegistry registry;
  std::string kind = "a";
  registry.Add("kind", &kind, {"a", "b"}, "a choice");
  const std::string m = InputErrorOf([&] { registry.Set("kind=gau\x8d\x8c" "eqton"); });
  EXPECT_THAT(m, HasSubstr("--set"));
  EXPECT_THAT(m, HasSubstr("'kind'"));
  EXPECT_THAT(m, HasSubstr("not valid UTF-8"));
  EXPECT_THAT(InputErrorOf([] { sim::LoadScenario("maze\xff"); }), HasSubstr("not valid UTF-8"));
  // An error message quoting such a value does not itself fail.
  const nlohmann::json doc = {{"name", std::string("a\x8d")}};
  EXPECT_THAT(InputErrorOf([&] { sim::JsonNode(doc, "f.json").At("name").Fail("bad"); }), HasSubstr("bad"));
}

TEST(FuzzFindings, ShapesTooThinForThePhysicsEngineAreRejected) {
  nlohmann::json doc = Room(20.0);
  doc["walls"] = {{{"box", {{"min", {8.6, 16.0}}, {"max", {16.0, 16.0000000004}}}}}};
  EXPECT_THAT(InputErrorOf([&] { sim::ParseScenario(doc, "thin.json"); }), HasSubstr("box thinner than 1 cm"));
  doc["walls"] = {{{"polygon", {{1.0, 1.0}, {9.0, 1.0}, {5.0, 1.003}}}}};  // a sliver 3 mm high
  EXPECT_THAT(InputErrorOf([&] { sim::ParseScenario(doc, "thin.json"); }), HasSubstr("polygon thinner than 1 cm"));
  doc["walls"] = {{{"box", {{"min", {8.6, 16.0}}, {"max", {16.0, 16.02}}}}}};  // 2 cm: a world
  EXPECT_NO_THROW(sim::World(sim::ParseScenario(doc, "thin.json"), sim::SimParams{}));
}

}  // namespace
}  // namespace mldm
