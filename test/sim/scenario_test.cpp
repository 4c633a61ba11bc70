#include "sim/scenario.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/input.h"
#include "sim/world.h"
#include "test_worlds.h"

namespace mldm::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text) {
  try {
    test::ParseInline(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, ParsesEveryShapeKind) {
  const ScenarioSpec s = test::ParseInline(R"({
    "format": "mldm-ast/scenario@1", "name": "shapes",
    "bounds": {"min": [0, 0], "max": [40, 20]},
    "start": {"x": 2, "y": 2, "theta": 0.5},
    "walls": [{"chain": [[10, 0], [10, 8]]}],
    "obstacles": [{"polygon": [[20, 5], [22, 5], [21, 7]]}, {"circle": {"center": [30, 10], "radius": 1.5}},
                  {"box": {"min": [5, 12], "max": [7, 14]}}],
    "fences": [{"chain": [[15, 15], [25, 15]]}],
    "terrain": {"resolution_m": 0.5, "default": {"roughness_m": 0.01},
                "regions": [{"circle": {"center": [30, 3], "radius": 2}, "slope_rad": 0.3},
                            {"box": {"min": [35, 15], "max": [38, 18]}, "lethal": true, "step_m": 2}]}
  })");
  EXPECT_EQ(s.name, "shapes");
  EXPECT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.obstacles.size(), 3u);
  EXPECT_EQ(s.fences.size(), 1u);
  ASSERT_EQ(s.terrain.size(), 2u);
  EXPECT_TRUE(s.terrain[1].lethal);
  EXPECT_DOUBLE_EQ(s.terrain[0].features.slope_rad, 0.3);
  EXPECT_DOUBLE_EQ(s.terrain_default.roughness_m, 0.01);
  EXPECT_DOUBLE_EQ(s.start.theta, 0.5);
  // Round trip through the expanded form.
  const ScenarioSpec again = ParseScenario(ScenarioToJson(s), "roundtrip");
  EXPECT_EQ(ScenarioToJson(again).dump(), ScenarioToJson(s).dump());
}

TEST(ScenarioBadInput, MissingFile) {
  try {
    LoadScenario("/nonexistent/dir/world.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("/nonexistent/dir/world.json"), HasSubstr("no such file")));
  }
}

TEST(ScenarioBadInput, MalformedJson) {
  const auto path = std::filesystem::temp_directory_path() / "mldm_malformed.json";
  std::ofstream(path) << R"({"format": "mldm-ast/scenario@1", "bounds": )";
  try {
    LoadScenario(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr("malformed JSON")));
  }
  std::filesystem::remove(path);
}

TEST(ScenarioBadInput, NaNIsNotJson) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [NaN, 5]}})"),
              HasSubstr("malformed JSON"));
}

TEST(ScenarioBadInput, WrongFormatVersion) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@9"})"),
              AllOf(HasSubstr("inline.json"), HasSubstr("field 'format'"), HasSubstr("scenario@9")));
}

TEST(ScenarioBadInput, WrongType) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, "a"], "max": [5, 5]},
                          "start": {"x": 1, "y": 1}})"),
              AllOf(HasSubstr("field 'bounds.min[1]'"), HasSubstr("\"a\""), HasSubstr("expected a number")));
}

TEST(ScenarioBadInput, ZeroOrNegativeSize) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [0, 5]},
                          "start": {"x": 1, "y": 1}})"),
              HasSubstr("field 'bounds.max'"));
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [9, 9]},
                          "start": {"x": 1, "y": 1}, "obstacles": [{"circle": {"center": [5, 5], "radius": -1}}]})"),
              AllOf(HasSubstr("field 'obstacles[0].circle.radius'"), HasSubstr("-1"), HasSubstr("greater than zero")));
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [9, 9]},
                          "start": {"x": 1, "y": 1}, "terrain": {"resolution_m": 0}})"),
              HasSubstr("field 'terrain.resolution_m' = 0"));
}

TEST(ScenarioBadInput, UnknownFieldAndGenerator) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bonds": {}})"),
              AllOf(HasSubstr("field 'bonds'"), HasSubstr("unknown field")));
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "generator": {"family": "forest"}})"),
              AllOf(HasSubstr("field 'generator.family'"), HasSubstr("\"forest\""), HasSubstr("unknown generator")));
  try {
    LoadScenario("maze:-3");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("-3"));
  }
}

TEST(ScenarioBadInput, StartOutsideOrBlocked) {
  EXPECT_THAT(ErrorOf(R"({"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [9, 9]},
                          "start": {"x": 12, "y": 1}})"),
              HasSubstr("field 'start'"));
  const ScenarioSpec blocked = test::ParseInline(R"({"format": "mldm-ast/scenario@1",
      "bounds": {"min": [0, 0], "max": [9, 9]}, "start": {"x": 4.5, "y": 4.5},
      "obstacles": [{"circle": {"center": [4.5, 4.5], "radius": 1}}]})");
  EXPECT_THROW(World(blocked, SimParams{}), InputError);
}

TEST(ScenarioBadInput, MessagesAreOneLine) {
  const std::string msg = ErrorOf("{\"format\": \"mldm-ast/scenario@1\",\n \"bounds\": \n");
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace mldm::sim
