// Tests of the procedural generators (sim/generators.cpp) through the scenario API: determinism,
// size, a safe start, parameter errors, well-formed shapes and each family's character.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/geometry.h"
#include "sim/input.h"
#include "sim/scenario.h"

using mldm::sim::Chain;
using mldm::sim::Circle;
using mldm::sim::InputError;
using mldm::sim::Polygon;
using mldm::sim::ScenarioSpec;
using mldm::sim::Shape;
using mldm::sim::Vec2;

namespace {

const std::vector<std::string> kFamilies = {"subway", "maze", "cave"};

std::string Dump(const ScenarioSpec& spec) { return mldm::sim::ScenarioToJson(spec).dump(); }

ScenarioSpec Generate(const std::string& family, const nlohmann::json& params) {
  return mldm::sim::ParseScenario(
      nlohmann::json{{"format", "mldm-ast/scenario@1"}, {"generator", {{"family", family}, {"params", params}}}},
      "x.json");
}

// The message of the InputError that generating with `params` raises; empty if none.
std::string ErrorOf(const std::string& family, const nlohmann::json& params) {
  try {
    Generate(family, params);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<const Shape*> Solids(const ScenarioSpec& spec) {
  std::vector<const Shape*> out;
  for (const auto& s : spec.walls) out.push_back(&s);
  for (const auto& s : spec.obstacles) out.push_back(&s);
  return out;
}

// Inside the region bounded by the closed chains (even-odd over all of them); true when the
// scenario has none (its free space is then what the polygons leave).
bool InsideChainedFreeSpace(const ScenarioSpec& spec, Vec2 p) {
  int chains = 0, containing = 0;
  for (const auto& s : spec.walls)
    if (const auto* c = std::get_if<Chain>(&s); c && c->closed) {
      ++chains;
      containing += mldm::sim::PointInShape(s, p) ? 1 : 0;
    }
  return chains == 0 || containing % 2 == 1;
}

bool ProperlyCross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = mldm::sim::Cross(b - a, c - a), d2 = mldm::sim::Cross(b - a, d - a);
  const double d3 = mldm::sim::Cross(d - c, a - c), d4 = mldm::sim::Cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

}  // namespace

TEST(Generators, SameSeedGivesTheSameWorld) {
  for (const auto& family : kFamilies) {
    EXPECT_EQ(Dump(mldm::sim::LoadScenario(family)), Dump(mldm::sim::LoadScenario(family))) << family;
    EXPECT_EQ(Dump(mldm::sim::LoadScenario(family + ":7")), Dump(mldm::sim::LoadScenario(family + ":7"))) << family;
  }
}

TEST(Generators, DifferentSeedsGiveDifferentWorlds) {
  for (const auto& family : kFamilies) {
    const std::string first = Dump(mldm::sim::LoadScenario(family));
    const std::string seven = Dump(mldm::sim::LoadScenario(family + ":7"));
    const std::string eight = Dump(mldm::sim::LoadScenario(family + ":8"));
    EXPECT_NE(first, seven) << family;
    EXPECT_NE(seven, eight) << family;
  }
}

TEST(Generators, NameIsTheFamilyAndGeneratorIsRecorded) {
  for (const auto& family : kFamilies) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(family + ":3");
    EXPECT_EQ(spec.name, family);
    ASSERT_TRUE(spec.generator.has_value());
    EXPECT_EQ(spec.generator->family, family);
    EXPECT_EQ(spec.generator->seed, 3u);
  }
}

// Several thousand m2: more than a robot at 1 m/s sweeping a 8 m wide swath covers in
// 20 minutes would be 9600 m2 in open space, and far less in corridors; 5000 m2 is the floor.
TEST(Generators, FreeAreaIsLargeAndWorldIsModerate) {
  for (const auto& family : kFamilies)
    for (const std::string& name : {family, family + ":7"}) {
      const ScenarioSpec spec = mldm::sim::LoadScenario(name);
      EXPECT_GE(spec.stated_free_area_m2, 5000.0) << name;
      const Vec2 size = spec.bounds_max - spec.bounds_min;
      EXPECT_GE(size.x, 80.0) << name;
      EXPECT_LE(size.x, 180.0) << name;
      EXPECT_GE(size.y, 80.0) << name;
      EXPECT_LE(size.y, 180.0) << name;
      EXPECT_LE(spec.stated_free_area_m2, size.x * size.y) << name;
    }
}

TEST(Generators, StartIsOnSafeFreeFloor) {
  for (const auto& family : kFamilies)
    for (const std::string& name : {family, family + ":7", family + ":8"}) {
      const ScenarioSpec spec = mldm::sim::LoadScenario(name);
      const Vec2 start = spec.start.position();
      EXPECT_GT(start.x, spec.bounds_min.x) << name;
      EXPECT_LT(start.x, spec.bounds_max.x) << name;
      EXPECT_GT(start.y, spec.bounds_min.y) << name;
      EXPECT_LT(start.y, spec.bounds_max.y) << name;
      for (const Shape* s : Solids(spec)) {
        if (!std::holds_alternative<Chain>(*s)) {
          EXPECT_FALSE(mldm::sim::PointInShape(*s, start)) << name;
        }
      }
      EXPECT_TRUE(InsideChainedFreeSpace(spec, start)) << name;
      for (const auto& region : spec.terrain) {
        if (region.lethal) {
          EXPECT_FALSE(mldm::sim::PointInShape(region.shape, start)) << name;
        }
      }
      // Far from walls: a robot-sized disc around the start is free in every direction.
      for (int k = 0; k < 16; ++k) {
        const double a = k * 3.14159265358979 / 8.0;
        const Vec2 p = start + Vec2{std::cos(a), std::sin(a)} * 1.5;
        for (const Shape* s : Solids(spec)) {
          if (!std::holds_alternative<Chain>(*s)) {
            EXPECT_FALSE(mldm::sim::PointInShape(*s, p)) << name;
          }
        }
        EXPECT_TRUE(InsideChainedFreeSpace(spec, p)) << name;
      }
    }
}

TEST(Generators, UnknownParameterIsRejected) {
  for (const auto& family : kFamilies) {
    EXPECT_THROW(Generate(family, {{"bogus", 1}}), InputError) << family;
    EXPECT_NE(ErrorOf(family, {{"bogus", 1}}).find("generator.params.bogus"), std::string::npos) << family;
  }
}

TEST(Generators, OutOfRangeParameterIsRejected) {
  const std::vector<std::pair<std::string, nlohmann::json>> cases = {
      {"subway", {{"rows", 0}}},           {"subway", {{"extra_door_p", 1.5}}}, {"subway", {{"cols", 2.5}}},
      {"maze", {{"loop_p", -0.1}}},        {"maze", {{"width_min_m", 1.0}}},    {"maze", {{"rows", 1000}}},
      {"cave", {{"passage_min_m", 1.0}}},  {"cave", {{"chambers", 1}}},         {"cave", {{"size_m", "big"}}},
  };
  for (const auto& [family, params] : cases) {
    const std::string key = params.begin().key();
    EXPECT_THROW(Generate(family, params), InputError) << family << " " << key;
    EXPECT_NE(ErrorOf(family, params).find("generator.params." + key), std::string::npos)
        << family << " " << key << ": " << ErrorOf(family, params);
  }
}

TEST(Generators, ContradictoryParametersAreRejected) {
  EXPECT_NE(ErrorOf("subway", {{"room_min_m", 30.0}}).find("generator.params.room_min_m"), std::string::npos);
  EXPECT_NE(ErrorOf("subway", {{"door_max_m", 20.0}}).find("generator.params.door_max_m"), std::string::npos);
  EXPECT_NE(ErrorOf("maze", {{"width_min_m", 3.0}, {"width_max_m", 2.5}}).find("generator.params.width_max_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("cave", {{"chamber_min_m", 12.0}, {"chamber_max_m", 8.0}}).find("generator.params.chamber_max_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("cave", {{"passage_min_m", 5.0}}).find("generator.params.passage_min_m"), std::string::npos);
}

TEST(Generators, ParametersShapeTheWorld) {
  const ScenarioSpec small = Generate("maze", {{"rows", 6}, {"cols", 8}});
  const ScenarioSpec big = mldm::sim::LoadScenario("maze");
  EXPECT_LT(small.bounds_max.x, big.bounds_max.x);
  EXPECT_LT(small.stated_free_area_m2, big.stated_free_area_m2 / 5.0);
  EXPECT_EQ(Generate("subway", nlohmann::json::object()).stated_free_area_m2, mldm::sim::LoadScenario("subway").stated_free_area_m2);
  EXPECT_TRUE(Generate("cave", {{"rocks", 0}}).obstacles.empty());
}

// The generated geometry reads back through the parser unchanged, and every shape is valid:
// polygons and closed chains simple with no two consecutive vertices closer than 0.01 m, and
// everything inside the bounds.
TEST(Generators, ShapesAreWellFormed) {
  for (const auto& family : kFamilies) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(family);
    const ScenarioSpec again = mldm::sim::ParseScenario(mldm::sim::ScenarioToJson(spec), "again.json");
    EXPECT_EQ(Dump(spec), Dump(again)) << family;
    for (const Shape* s : Solids(spec)) {
      const auto box = mldm::sim::BoundsOf(*s);
      EXPECT_GE(box.lo.x, spec.bounds_min.x - 1e-9) << family;
      EXPECT_GE(box.lo.y, spec.bounds_min.y - 1e-9) << family;
      EXPECT_LE(box.hi.x, spec.bounds_max.x + 1e-9) << family;
      EXPECT_LE(box.hi.y, spec.bounds_max.y + 1e-9) << family;
      if (const auto* c = std::get_if<Circle>(s)) {
        EXPECT_GT(c->radius, 0.0) << family;
        continue;
      }
      const std::vector<Vec2>& pts =
          std::holds_alternative<Polygon>(*s) ? std::get<Polygon>(*s).points : std::get<Chain>(*s).points;
      if (const auto* c = std::get_if<Chain>(s)) {
        EXPECT_TRUE(c->closed) << family;
      }
      ASSERT_GE(pts.size(), 3u) << family;
      EXPECT_GT(std::fabs(mldm::sim::PolygonArea(pts)), 1e-3) << family;
      const std::size_t n = pts.size();
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_GE(mldm::sim::Norm(pts[(i + 1) % n] - pts[i]), 0.01) << family << " vertex " << i;
        for (std::size_t j = i + 2; j < n; ++j) {
          if (i == 0 && j == n - 1) continue;  // neighbours through the closing edge
          EXPECT_FALSE(ProperlyCross(pts[i], pts[i + 1], pts[j], pts[(j + 1) % n])) << family << " " << i << "/" << j;
        }
      }
    }
    for (const auto& region : spec.terrain) {
      if (region.lethal) {
        EXPECT_GE(region.features.step_m, 2.0) << family;
      }
    }
  }
}

TEST(Subway, SmoothFloorAndNoObstacles) {
  for (const char* name : {"subway", "subway:7"}) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(name);
    EXPECT_TRUE(spec.obstacles.empty()) << name;
    EXPECT_EQ(spec.terrain_default, mldm::sim::TerrainFeatures{}) << name;
    for (const auto& region : spec.terrain) {
      EXPECT_FALSE(region.lethal) << name;
      EXPECT_EQ(region.features, mldm::sim::TerrainFeatures{}) << name;
    }
    // 4 x 5 rooms of 18-26 m with 0.6 m walls: the rooms alone give 20 * 18^2 .. 20 * 26^2.
    EXPECT_GE(spec.stated_free_area_m2, 20 * 18.0 * 18.0 * 0.95) << name;
    EXPECT_LE(spec.stated_free_area_m2, 20 * 26.0 * 26.0 * 1.02) << name;
  }
}

// The maze's stated area against its corridor grid. Rows of the maze have heights h_r and
// columns widths w_c, so the cells alone cover exactly (sum w_c)(sum h_r) =
// rows * cols * mean_w * mean_h, with the means read off the bounds (the grid is 27 walls of
// 0.5 m plus 26 corridors each way). Every opened wall adds 0.5 m x one corridor width: the
// rows*cols - 1 openings of the spanning tree add about wall / mean width = 0.5 / 3 = 17 %,
// the loops (8 % of the ~650 remaining inner walls) about 1 % more, and the few rocks subtract
// under 0.1 %. So the ratio should be 1.16-1.20; [1.10, 1.28] leaves room for the spread of
// the means (2.8-3.2 m). Against the nominal mean width of 3 m (rows*cols*9 m2), the sample
// means of 26 widths drawn in [2, 4] m move the cell area by up to about 15 %, hence the looser
// [0.95, 1.45].
TEST(Maze, StatedAreaMatchesTheCorridorGrid) {
  constexpr int kRows = 26, kCols = 26;
  constexpr double kWall_m = 0.5;
  for (const char* name : {"maze", "maze:7", "maze:8"}) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(name);
    const double mean_w = (spec.bounds_max.x - spec.bounds_min.x - (kCols + 1) * kWall_m) / kCols;
    const double mean_h = (spec.bounds_max.y - spec.bounds_min.y - (kRows + 1) * kWall_m) / kRows;
    EXPECT_GE(mean_w, 2.0) << name;
    EXPECT_LE(mean_w, 4.0) << name;
    const double ratio = spec.stated_free_area_m2 / (kRows * kCols * mean_w * mean_h);
    EXPECT_GE(ratio, 1.10) << name;
    EXPECT_LE(ratio, 1.28) << name;
    const double nominal = spec.stated_free_area_m2 / (kRows * kCols * 3.0 * 3.0);
    EXPECT_GE(nominal, 0.95) << name;
    EXPECT_LE(nominal, 1.45) << name;
  }
}

TEST(Maze, HasComplexTerrainAndSmallRocks) {
  const ScenarioSpec spec = mldm::sim::LoadScenario("maze");
  int lethal = 0, sloped = 0, rough = 0;
  for (const auto& region : spec.terrain) {
    lethal += region.lethal ? 1 : 0;
    sloped += region.features.slope_rad > 0.0 ? 1 : 0;
    rough += region.features.roughness_m > 0.0 ? 1 : 0;
  }
  EXPECT_GT(lethal, 0);
  EXPECT_LE(lethal, 6);
  EXPECT_GT(sloped, 0);
  EXPECT_GT(rough, 0);
  for (const auto& s : spec.obstacles) {
    ASSERT_TRUE(std::holds_alternative<Circle>(s));
    EXPECT_GE(std::get<Circle>(s).radius, 0.2);
    EXPECT_LE(std::get<Circle>(s).radius, 0.35);
  }
}

TEST(Cave, HasDropOffsSlopesAndRocks) {
  for (const char* name : {"cave", "cave:7"}) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(name);
    int lethal = 0, sloped = 0;
    for (const auto& region : spec.terrain) {
      lethal += region.lethal ? 1 : 0;
      sloped += region.features.slope_rad > 0.0 ? 1 : 0;
    }
    EXPECT_GT(lethal, 0) << name;
    EXPECT_GT(sloped, 0) << name;
    EXPECT_FALSE(spec.obstacles.empty()) << name;
  }
}

// The chains bound the free space the cave states: the area they enclose (outer loops less
// the rock islands inside them, found by nesting depth) less the rocks is within 3 % of it.
TEST(Cave, ChainsEncloseTheStatedArea) {
  for (const char* name : {"cave", "cave:7"}) {
    const ScenarioSpec spec = mldm::sim::LoadScenario(name);
    std::vector<const Chain*> chains;
    for (const auto& s : spec.walls)
      if (const auto* c = std::get_if<Chain>(&s)) chains.push_back(c);
    ASSERT_FALSE(chains.empty()) << name;
    double area_m2 = 0.0;
    for (const Chain* c : chains) {
      int depth = 0;
      for (const Chain* other : chains)
        if (other != c && mldm::sim::PointInPolygon(other->points, c->points.front())) ++depth;
      const double a = std::fabs(mldm::sim::PolygonArea(c->points));
      area_m2 += depth % 2 == 0 ? a : -a;
    }
    for (const auto& s : spec.obstacles)
      if (const auto* p = std::get_if<Polygon>(&s)) area_m2 -= std::fabs(mldm::sim::PolygonArea(p->points));
    EXPECT_NEAR(area_m2, spec.stated_free_area_m2, 0.03 * spec.stated_free_area_m2) << name;
  }
}
