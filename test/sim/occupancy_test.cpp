// Occupancy-grid maps (sim/occupancy.h): every map_server rule against values worked by hand,
// the readers' errors, and the worlds built from small maps written here.
#include "sim/occupancy.h"

#include <png.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/input.h"
#include "sim/scenario.h"
#include "sim/terrain.h"
#include "sim/world.h"

namespace mldm::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// A fresh directory for one test's files.
class MapFiles {
 public:
  MapFiles() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("mldm-maps-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~MapFiles() { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& bytes) const {
    std::ofstream(Path(name), std::ios::binary) << bytes;
    return Path(name);
  }
  // A P5 PGM of grey rows from the top.
  std::string Pgm(const std::string& name, const std::vector<std::vector<int>>& rows, int maxval = 255) const {
    std::string s = "P5\n# test\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n" + std::to_string(maxval) + "\n";
    for (const auto& r : rows)
      for (int v : r) {
        if (maxval > 255) s.push_back(static_cast<char>(v >> 8));
        s.push_back(static_cast<char>(v & 0xFF));
      }
    return Write(name, s);
  }
  // An 8-bit PNG with `channels` values a pixel (1, 2, 3 or 4), rows from the top.
  std::string Png(const std::string& name, int width, int channels, const std::vector<std::uint8_t>& data) const {
    const int height = static_cast<int>(data.size()) / (width * channels);
    FILE* f = std::fopen(Path(name).c_str(), "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    const int type[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGBA};
    png_set_IHDR(png, info, width, height, 8, type[channels], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int r = 0; r < height; ++r) png_write_row(png, const_cast<png_bytep>(data.data() + static_cast<std::size_t>(r) * width * channels));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    return Path(name);
  }
  std::string Yaml(const std::string& name, const std::string& text) const { return Write(name, text); }

 private:
  fs::path dir_;
};

// An n x n grey image (rows from the top): free (254) inside a one-pixel occupied (0) border.
std::vector<std::vector<int>> WalledRoom(int n) {
  std::vector<std::vector<int>> rows(n, std::vector<int>(n, 254));
  for (int k = 0; k < n; ++k) rows[0][k] = rows[n - 1][k] = rows[k][0] = rows[k][n - 1] = 0;
  return rows;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

MapMeta Meta(MapMode mode, bool negate = false) {
  MapMeta m;
  m.mode = mode;
  m.negate = negate;
  return m;  // occupied_thresh 0.65, free_thresh 0.196, as map_saver writes them
}

int Grey(int x, const MapMeta& m) {
  const std::uint8_t px[1] = {static_cast<std::uint8_t>(x)};
  return ClassifyPixel(px, 1, m);
}

TEST(OccupancyRules, TrinaryThresholdsOnTheOccupancyProbability) {
  const MapMeta m = Meta(MapMode::kTrinary);
  EXPECT_EQ(Grey(254, m), 0);    // p = 1/255 < 0.196
  EXPECT_EQ(Grey(0, m), 100);    // p = 1 > 0.65
  EXPECT_EQ(Grey(205, m), -1);   // map_saver's unknown: p = 50/255 = 0.19608, not below 0.196
  EXPECT_EQ(Grey(206, m), 0);    // p = 49/255 = 0.19216
  EXPECT_EQ(Grey(90, m), -1);    // p = 165/255 = 0.647, not above 0.65
  EXPECT_EQ(Grey(89, m), 100);   // p = 166/255 = 0.651
}

TEST(OccupancyRules, NegateSwapsBlackAndWhite) {
  const MapMeta m = Meta(MapMode::kTrinary, true);
  EXPECT_EQ(Grey(254, m), 100);  // p = 254/255
  EXPECT_EQ(Grey(0, m), 0);
  EXPECT_EQ(Grey(49, m), 0);     // p = 49/255 = 0.192
  EXPECT_EQ(Grey(50, m), -1);    // p = 50/255 = 0.19608, not below 0.196
}

TEST(OccupancyRules, ColoursAreAveragedAndTrinaryAveragesOpacityIn) {
  const MapMeta tri = Meta(MapMode::kTrinary);
  const std::uint8_t red[3] = {255, 0, 0};  // x = 85, p = 0.667
  EXPECT_EQ(ClassifyPixel(red, 3, tri), 100);
  const std::uint8_t pale[3] = {200, 255, 255};  // x = 236.67, p = 0.072
  EXPECT_EQ(ClassifyPixel(pale, 3, tri), 0);
  const std::uint8_t clear_white[2] = {254, 0};  // trinary: x = (254 + 0) / 2 = 127, p = 0.502
  EXPECT_EQ(ClassifyPixel(clear_white, 2, tri), -1);
  const std::uint8_t rgba[4] = {254, 254, 254, 255};  // x = 254.25, p = 0.003
  EXPECT_EQ(ClassifyPixel(rgba, 4, tri), 0);
}

TEST(OccupancyRules, ScaleMapsBetweenTheThresholdsAndTransparencyIsUnknown) {
  const MapMeta m = Meta(MapMode::kScale);
  // x = 150: p = 105/255 = 0.41176; 1 + 98 (0.41176 - 0.196) / (0.65 - 0.196) = 47.57, truncated.
  EXPECT_EQ(Grey(150, m), 47);
  EXPECT_EQ(Grey(205, m), 1);  // p = 0.19608, just inside: 1 + 98 * 0.00017, truncated (ROS 1's map_server)
  EXPECT_EQ(Grey(0, m), 100);
  EXPECT_EQ(Grey(254, m), 0);
  const std::uint8_t half_clear[2] = {150, 128};  // any transparency is unknown in scale mode
  EXPECT_EQ(ClassifyPixel(half_clear, 2, m), -1);
  const std::uint8_t opaque[2] = {150, 255};  // opacity is not averaged in: x = 150
  EXPECT_EQ(ClassifyPixel(opaque, 2, m), 47);
}

TEST(OccupancyRules, RawKeepsTheValueAndIgnoresNegate) {
  for (bool negate : {false, true}) {
    const MapMeta m = Meta(MapMode::kRaw, negate);
    EXPECT_EQ(Grey(0, m), 0);
    EXPECT_EQ(Grey(37, m), 37);
    EXPECT_EQ(Grey(100, m), 100);
    EXPECT_EQ(Grey(101, m), -1);
    EXPECT_EQ(Grey(255, m), -1);
  }
}

TEST(OccupancyImages, PgmBinaryTextSixteenBitAndComments) {
  MapFiles files;
  const RawImage a = ReadImage(files.Pgm("a.pgm", {{0, 128, 255}, {10, 20, 30}}));
  EXPECT_EQ(a.width, 3);
  EXPECT_EQ(a.height, 2);
  EXPECT_EQ(a.data, (std::vector<std::uint8_t>{0, 128, 255, 10, 20, 30}));
  const RawImage t = ReadImage(files.Write("t.pgm", "P2\n# a comment\n2 2 # after the size\n15\n0 15\n 7\n8\n"));
  // 7 * 255 / 15 = 119, 8 * 255 / 15 = 136, rounded.
  EXPECT_EQ(t.data, (std::vector<std::uint8_t>{0, 255, 119, 136}));
  // A comment may end at a carriage return too (netpbm's rule).
  const RawImage cr = ReadImage(files.Write("cr.pgm", std::string("P5\r# made on another system\r2 1\r255\r") + '\x01' + '\x02'));
  EXPECT_EQ(cr.data, (std::vector<std::uint8_t>{1, 2}));
  const RawImage w = ReadImage(files.Pgm("w.pgm", {{0, 65535, 32768}}, 65535));
  EXPECT_EQ(w.data, (std::vector<std::uint8_t>{0, 255, 128}));
}

TEST(OccupancyImages, PngGreyAlphaRgbAndRgba) {
  MapFiles files;
  const RawImage g = ReadImage(files.Png("g.png", 2, 1, {0, 254, 205, 100}));
  EXPECT_EQ(g.channels, 1);
  EXPECT_EQ(g.data, (std::vector<std::uint8_t>{0, 254, 205, 100}));
  const RawImage ga = ReadImage(files.Png("ga.png", 1, 2, {254, 0}));
  EXPECT_EQ(ga.channels, 2);
  EXPECT_EQ(ga.data, (std::vector<std::uint8_t>{254, 0}));
  const RawImage rgba = ReadImage(files.Png("rgba.png", 1, 4, {255, 0, 0, 200}));
  EXPECT_EQ(rgba.channels, 4);
  EXPECT_EQ(rgba.data, (std::vector<std::uint8_t>{255, 0, 0, 200}));
}

TEST(OccupancyImages, BadImagesNameTheFile) {
  MapFiles files;
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Path("none.pgm")); }), HasSubstr("none.pgm: image not found"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Write("x.pgm", "hello")); }), HasSubstr("not a PGM (P5 or P2) or PNG"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Write("short.pgm", "P5\n4 4\n255\nab")); }), HasSubstr("truncated"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Write("big.pgm", "P2\n1 1\n15\n16\n")); }), HasSubstr("above maxval 15"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Write("bad.png", std::string("\x89PNG\r\n\x1a\n", 8) + "garbage")); }),
              HasSubstr("not a readable PNG"));
  MapLimits small;
  small.max_cells = 5;
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Pgm("six.pgm", {{1, 2, 3}, {4, 5, 6}}), small); }),
              HasSubstr("more cells than the limit of 5"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Png("six.png", 3, 1, {1, 2, 3, 4, 5, 6}), small); }),
              HasSubstr("more cells than the limit of 5"));
  // The file limits: the image's bytes and the YAML's, checked before they are read.
  MapLimits tiny;
  tiny.max_file_bytes = 10;
  tiny.max_yaml_bytes = 10;
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Pgm("four.pgm", {{1, 2}, {3, 4}}), tiny); }), HasSubstr("four.pgm"));
  EXPECT_THAT(ErrorOf([&] { ReadImage(files.Pgm("four.pgm", {{1, 2}, {3, 4}}), tiny); }), HasSubstr("limit"));
  const std::string yaml = files.Yaml("long.yaml", "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  EXPECT_THAT(ErrorOf([&] { ReadMapYaml(yaml, tiny); }), HasSubstr("long.yaml"));
  EXPECT_THAT(ErrorOf([&] { ReadMapYaml(yaml, tiny); }), HasSubstr("limit"));
}

TEST(OccupancyYaml, FieldsDefaultsAndRelativeImage) {
  MapFiles files;
  const std::string y = files.Yaml("m.yaml", "image: m.pgm\nresolution: 0.05\norigin: [-1.5, 2.0, 0.25]\n");
  const MapMeta m = ReadMapYaml(y);
  EXPECT_EQ(m.image_path, files.Path("m.pgm"));
  EXPECT_DOUBLE_EQ(m.resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(m.origin.x, -1.5);
  EXPECT_DOUBLE_EQ(m.origin.theta, 0.25);
  EXPECT_FALSE(m.negate);
  EXPECT_DOUBLE_EQ(m.occupied_thresh, 0.65);
  EXPECT_DOUBLE_EQ(m.free_thresh, 0.196);
  EXPECT_EQ(m.mode, MapMode::kTrinary);
  const MapMeta n = ReadMapYaml(files.Yaml("n.yaml", "image: /abs/n.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 1\nmode: raw\n"));
  EXPECT_EQ(n.image_path, "/abs/n.png");
  EXPECT_TRUE(n.negate);
  EXPECT_EQ(n.mode, MapMode::kRaw);
}

TEST(OccupancyYaml, BadFieldsAreOneLineErrorsNamingTheField) {
  MapFiles files;
  auto error = [&](const std::string& body) {
    const std::string y = files.Yaml("bad.yaml", body);
    return ErrorOf([&] { ReadMapYaml(y); });
  };
  const std::string base = "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n";
  EXPECT_THAT(error("resolution: 0.05\norigin: [0, 0, 0]\n"), HasSubstr("bad.yaml: field 'image': missing"));
  EXPECT_THAT(error("image: m.pgm\nresolution: 0\norigin: [0, 0, 0]\n"), HasSubstr("resolution"));
  EXPECT_THAT(error("image: m.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n"), HasSubstr("must be positive"));
  EXPECT_THAT(error("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n"), HasSubstr("expected [x, y, yaw]"));
  EXPECT_THAT(error(base + "occupied_thresh: 1.5\n"), HasSubstr("occupied_thresh"));
  EXPECT_THAT(error(base + "free_thresh: -0.1\n"), HasSubstr("free_thresh"));
  EXPECT_THAT(error(base + "occupied_thresh: 0.3\nfree_thresh: 0.3\n"), HasSubstr("must be below occupied_thresh"));
  EXPECT_THAT(error(base + "mode: fancy\n"), HasSubstr("expected trinary, scale or raw"));
  EXPECT_THAT(error(base + "negate: maybe\n"), HasSubstr("negate"));
  EXPECT_THAT(error(base + "colour: red\n"), HasSubstr("field 'colour': unknown field"));
  EXPECT_THAT(error(base + "image: other.pgm\n"), HasSubstr("field 'image': given twice"));
  EXPECT_THAT(error("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 1e300]\n"), HasSubstr("origin[2]"));
  EXPECT_THAT(error("image: [a, b\n"), HasSubstr("not valid YAML"));
  EXPECT_THAT(error("- a\n- b\n"), HasSubstr("expected a mapping"));
  // The image named but not there.
  EXPECT_THAT(ErrorOf([&] { LoadOccupancyGrid(files.Yaml("lost.yaml", base)); }),
              AllOf(HasSubstr("lost.yaml: field 'image' = m.pgm"), HasSubstr("image not found")));
  // A map that, with its margin, is more than 5 km across: 100 cells of 50 m.
  files.Pgm("wide.pgm", std::vector<std::vector<int>>(100, std::vector<int>(100, 254)));
  EXPECT_THAT(ErrorOf([&] { LoadOccupancyGrid(files.Yaml("wide.yaml", "image: wide.pgm\nresolution: 50\norigin: [0, 0, 0]\n")); }),
              AllOf(HasSubstr("field 'resolution'"), HasSubstr("more than 5 km")));
}

TEST(OccupancyGridTest, CellsCountFromTheBottomLeftAndFollowTheOrigin) {
  MapFiles files;
  // Top-left pixel black: it is cell (0, 1), the row nearest y = max.
  files.Pgm("o.pgm", {{0, 254, 254}, {254, 254, 205}});
  const OccupancyGrid g = LoadOccupancyGrid(files.Yaml("o.yaml", "image: o.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 1.5707963267948966]\n"));
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(g.At(0, 1), 100);
  EXPECT_EQ(g.At(0, 0), 0);
  EXPECT_EQ(g.At(2, 0), -1);
  // Yaw 90 degrees: the map's x axis points along the world's y. Cell (0, 0)'s centre is
  // (0.25, 0.25) in the map, (1 - 0.25, 2 + 0.25) in the world.
  const Vec2 c = g.CellCenter(0, 0);
  EXPECT_NEAR(c.x, 0.75, 1e-12);
  EXPECT_NEAR(c.y, 2.25, 1e-12);
  int i = -1, j = -1;
  ASSERT_TRUE(g.CellAt({0.6, 3.1}, i, j));  // map (1.1, 0.4): cell (2, 0)
  EXPECT_EQ(i, 2);
  EXPECT_EQ(j, 0);
  EXPECT_FALSE(g.CellAt({1.2, 2.1}, i, j));  // map (0.1, -0.2): below the grid
  Vec2 lo, hi;
  g.Bounds(lo, hi);
  EXPECT_NEAR(lo.x, 0.0, 1e-12);
  EXPECT_NEAR(hi.y, 3.5, 1e-12);
}

ScenarioSpec ParseWith(const std::string& json, const MapFiles& files) {
  return ParseScenario(nlohmann::json::parse(json), files.Path("s.json"), files.Path(""));
}

TEST(OccupancyWorld, CorridorWallsBoundsAndTheChosenStart) {
  // The shipped corridor map: 12 x 3 m at 0.1 m, free x 0.5..11.5, y 0.5..2.5 in the map,
  // origin (-6, -1.5). Free cells are columns 5 to 114 and rows 5 to 24. The clearest are 10
  // cells (centre to centre) from a solid one: rows 14 and 15, columns 14 to 105. The lowest
  // index is (14, 14), centred at map (1.45, 1.45), world (-4.55, -0.05), 0.95 m from a wall.
  const ScenarioSpec s = LoadScenario(std::string(MLDM_SOURCE_DIR) + "/scenarios/maps/corridor.yaml");
  EXPECT_EQ(s.name, "corridor");
  EXPECT_NEAR(s.start.x, -4.55, 1e-9);
  EXPECT_NEAR(s.start.y, -0.05, 1e-9);
  EXPECT_DOUBLE_EQ(s.start.theta, 0.0);
  EXPECT_NEAR(s.stated_free_area_m2, 22.0, 1e-9);  // 110 x 20 cells of 0.01 m2
  EXPECT_NEAR(s.bounds_min.x, -6.1, 1e-9);
  EXPECT_NEAR(s.bounds_max.y, 1.6, 1e-9);
  ASSERT_EQ(s.walls.size(), 1u);  // one loop around the free rectangle
  const auto& loop = std::get<Chain>(s.walls[0]);
  EXPECT_TRUE(loop.closed);
  // The free rectangle's edges, traced at the cell edges (x = +-5.5, y = +-1); marching squares
  // cuts each corner by half a cell, so 8 points.
  EXPECT_EQ(loop.points.size(), 8u);
  for (const Vec2 p : loop.points) {
    EXPECT_LE(std::fabs(p.x), 5.5 + 1e-9);
    EXPECT_LE(std::fabs(p.y), 1.0 + 1e-9);
    EXPECT_TRUE(std::fabs(std::fabs(p.x) - 5.5) < 1e-9 || std::fabs(std::fabs(p.y) - 1.0) < 1e-9) << p.x << ", " << p.y;
  }
  const World w(s, SimParams{});
  EXPECT_NEAR(w.FreeAreaM2(), 22.0, 1.0);
}

TEST(OccupancyWorld, UnknownSpaceIsSolid) {
  // 8 x 8 m; free 7.6 x 3.8 m plus 2.8 x 3.8 m of the far half; the rest of it unknown.
  const ScenarioSpec s = LoadScenario(std::string(MLDM_SOURCE_DIR) + "/scenarios/maps/unknown.yaml");
  EXPECT_NEAR(s.stated_free_area_m2, 7.6 * 3.8 + 2.8 * 3.8, 1e-9);
  const World w(s, SimParams{});
  // The unknown part is walled off: not in the world's free space, and no ray crosses into it.
  const GridSpec& cells = w.coverage_grid();
  EXPECT_FALSE(w.free_cells()[cells.Index(cells.CellX(6.0), cells.CellY(6.0))]);
  EXPECT_TRUE(w.free_cells()[cells.Index(cells.CellX(1.5), cells.CellY(6.0))]);
  EXPECT_NEAR(w.FreeAreaM2(), s.stated_free_area_m2, 0.05 * s.stated_free_area_m2);  // the coverage grid is coarser
  EXPECT_NEAR(w.CastRay({5.0, 2.0}, std::numbers::pi / 2, 10.0), 2.0, 0.06);  // stops at y = 4
}

TEST(OccupancyWorld, StartMaskAndFingerprintRules) {
  MapFiles files;
  std::vector<std::vector<int>> rows = WalledRoom(20);
  files.Pgm("room.pgm", rows);
  files.Yaml("room.yaml", "image: room.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n");
  // A given start must lie on a drivable cell.
  EXPECT_THAT(ErrorOf([&] {
                ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "room.yaml"}, "start": {"x": 0.1, "y": 2}})", files);
              }),
              HasSubstr("start lies on an occupied cell"));
  EXPECT_THAT(ErrorOf([&] {
                ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "room.yaml"}, "bounds": {"min": [0, 0], "max": [1, 1]}})", files);
              }),
              HasSubstr("not allowed with an occupancy map"));
  const ScenarioSpec given = ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "room.yaml"}, "start": {"x": 1, "y": 2, "theta": 0.5}})", files);
  EXPECT_DOUBLE_EQ(given.start.x, 1.0);
  EXPECT_DOUBLE_EQ(given.start.theta, 0.5);
  // The source names the map by absolute path and fingerprint; a changed map is refused.
  const nlohmann::json src = given.source;
  EXPECT_EQ(src["occupancy"]["yaml"], files.Path("room.yaml"));
  EXPECT_EQ(src["occupancy"]["fingerprint"].get<std::string>().size(), 16u);
  EXPECT_NO_THROW(ScenarioFromSource(src, "case.json: scenario"));
  rows[5][5] = 0;
  files.Pgm("room.pgm", rows);
  EXPECT_THAT(ErrorOf([&] { ScenarioFromSource(src, "case.json: scenario"); }), HasSubstr("the map has changed"));
  // A map with no free cell.
  files.Pgm("solid.pgm", {{0, 0}, {0, 205}});
  files.Yaml("solid.yaml", "image: solid.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n");
  EXPECT_THAT(ErrorOf([&] { ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "solid.yaml"}})", files); }),
              HasSubstr("the map has no free cell"));
  // Speckle: a checkerboard would trace into a wall loop a cell; past 20000 regions it is refused.
  std::vector<std::vector<int>> board(300, std::vector<int>(300, 254));
  for (int j = 0; j < 300; ++j)
    for (int i = 0; i < 300; ++i)
      if ((i + j) % 2) board[j][i] = 0;
  files.Pgm("board.pgm", board);
  files.Yaml("board.yaml", "image: board.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n");
  EXPECT_THAT(ErrorOf([&] { ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "board.yaml"}, "start": {"x": 0.25, "y": 0.25}})", files); }),
              AllOf(HasSubstr("field 'occupancy'"), HasSubstr("separate free regions and solid islands")));
  // Free, but nowhere 0.5 m clear.
  files.Pgm("tight.pgm", {{0, 0, 0}, {0, 254, 0}, {0, 0, 0}});
  files.Yaml("tight.yaml", "image: tight.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n");
  EXPECT_THAT(ErrorOf([&] { ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "tight.yaml"}})", files); }),
              HasSubstr("0.5 m clear"));
}

TEST(OccupancyWorld, MasksPaintLethalGroundAndFeatures) {
  MapFiles files;
  std::vector<std::vector<int>> rows = WalledRoom(40);
  files.Pgm("room.pgm", rows);
  files.Yaml("room.yaml", "image: room.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n");
  // Keep-out: a 1 m cell at map (6..7, 6..7) is occupied; the rest free.
  std::vector<std::vector<int>> keep(10, std::vector<int>(10, 254));
  keep[3][6] = 0;  // row 3 from the top of 10 rows is j = 6
  files.Pgm("keep.pgm", keep);
  files.Yaml("keep.yaml", "image: keep.pgm\nresolution: 1.0\norigin: [0, 0, 0]\n");
  // Speed: scale mode, grey 150 (occupancy 47) over map (2..3, 2..3), 0 (100) over (3..4, 2..3).
  std::vector<std::vector<int>> speed(10, std::vector<int>(10, 254));
  speed[7][2] = 150;
  speed[7][3] = 0;
  files.Pgm("speed.pgm", speed);
  files.Yaml("speed.yaml", "image: speed.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nmode: scale\n");
  const ScenarioSpec s = ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "room.yaml"},
      "terrain": {"masks": [{"yaml": "keep.yaml", "feature": "lethal"},
                            {"yaml": "speed.yaml", "feature": "roughness_m", "from": 0.02, "to": 0.12}]}})",
                                   files);
  ASSERT_EQ(s.terrain_masks.size(), 2u);
  const TerrainField t(s);
  EXPECT_TRUE(t.IsLethal({6.5, 6.5}));
  EXPECT_FALSE(t.IsLethal({5.5, 6.5}));
  EXPECT_NEAR(t.FeaturesAt({2.5, 2.5}).roughness_m, 0.02 + 0.10 * 0.47, 1e-12);
  EXPECT_NEAR(t.FeaturesAt({3.5, 2.5}).roughness_m, 0.12, 1e-12);
  EXPECT_DOUBLE_EQ(t.FeaturesAt({5.5, 5.5}).roughness_m, 0.0);  // free mask cells are left alone
  EXPECT_THAT(ErrorOf([&] {
                ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "room.yaml"},
                  "terrain": {"masks": [{"yaml": "speed.yaml", "feature": "colour", "to": 1}]}})", files);
              }),
              HasSubstr("expected lethal, slope_rad, step_m or roughness_m"));
  // The expanded scenario keeps the masks by reference, and reads back the same.
  const ScenarioSpec again = ParseScenario(ScenarioToJson(s), "expanded.json");
  ASSERT_EQ(again.terrain_masks.size(), 2u);
  const TerrainField t2(again);
  EXPECT_TRUE(t2.IsLethal({6.5, 6.5}));
  EXPECT_NEAR(t2.FeaturesAt({2.5, 2.5}).roughness_m, 0.02 + 0.10 * 0.47, 1e-12);
}

TEST(OccupancyWorld, NegateAndRawMapsOfTheSameRoomGiveTheSameWorld) {
  // One room with a pillar and an unknown corner, drawn three ways: map_saver's greys; negated
  // (free black, occupied white, unknown 50: p = 50 / 255 = 0.196, not below free_thresh); and
  // raw (0 free, 100 occupied, 255 unknown).
  MapFiles files;
  auto draw = [](int free, int occupied, int unknown) {
    std::vector<std::vector<int>> rows(24, std::vector<int>(30, free));
    for (int k = 0; k < 30; ++k) rows[0][k] = rows[23][k] = occupied;
    for (int k = 0; k < 24; ++k) rows[k][0] = rows[k][29] = occupied;
    for (int j = 10; j < 13; ++j)
      for (int i = 14; i < 17; ++i) rows[j][i] = occupied;
    for (int j = 1; j < 6; ++j)
      for (int i = 22; i < 29; ++i) rows[j][i] = unknown;
    return rows;
  };
  files.Pgm("plain.pgm", draw(254, 0, 205));
  files.Pgm("negated.pgm", draw(0, 254, 50));
  files.Pgm("raw.pgm", draw(0, 100, 255));
  files.Yaml("plain.yaml", "image: plain.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n");
  files.Yaml("negated.yaml", "image: negated.pgm\nresolution: 0.25\norigin: [0, 0, 0]\nnegate: 1\n");
  files.Yaml("raw.yaml", "image: raw.pgm\nresolution: 0.25\norigin: [0, 0, 0]\nmode: raw\n");
  const OccupancyGrid plain = LoadOccupancyGrid(files.Path("plain.yaml"));
  EXPECT_EQ(plain.At(15, 12), 100);  // the pillar: image rows 10..12 are j = 11..13
  EXPECT_EQ(plain.At(25, 20), -1);   // the unknown corner: image rows 1..5 are j = 18..22
  EXPECT_EQ(plain.At(5, 5), 0);
  const ScenarioSpec a = LoadScenario(files.Path("plain.yaml"));
  for (const char* other : {"negated.yaml", "raw.yaml"}) {
    EXPECT_EQ(LoadOccupancyGrid(files.Path(other)).value, plain.value) << other;
    const ScenarioSpec b = LoadScenario(files.Path(other));
    EXPECT_EQ(b.walls.size(), a.walls.size()) << other;
    EXPECT_DOUBLE_EQ(b.start.x, a.start.x) << other;
    EXPECT_DOUBLE_EQ(b.start.y, a.start.y) << other;
    EXPECT_DOUBLE_EQ(b.stated_free_area_m2, a.stated_free_area_m2) << other;
  }
  // 30 x 24 cells; free: 28 x 22 inside the border, less the 3 x 3 pillar and the 7 x 5 corner.
  EXPECT_DOUBLE_EQ(a.stated_free_area_m2, (28 * 22 - 9 - 35) * 0.0625);
  EXPECT_EQ(a.walls.size(), 2u);  // the outer loop (round the unknown corner too) and the pillar
}

TEST(OccupancyWorld, ScaleMapsIntermediateCellsAreRoughGround) {
  MapFiles files;
  std::vector<std::vector<int>> rows = WalledRoom(20);
  rows[10][10] = 150;  // occupancy 47: drivable, roughness 0.2 * 0.47
  files.Pgm("m.pgm", rows);
  files.Yaml("m.yaml", "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nmode: scale\n");
  const ScenarioSpec s = ParseWith(R"({"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "m.yaml"}, "terrain": {"resolution_m": 0.5}})", files);
  ASSERT_EQ(s.terrain_masks.size(), 1u);
  const TerrainField t(s);
  // Row 10 from the top of 20 is j = 9: the cell spans map (5..5.5, 4.5..5).
  EXPECT_NEAR(t.FeaturesAt({5.25, 4.75}).roughness_m, 0.2 * 0.47, 1e-12);
  EXPECT_DOUBLE_EQ(t.FeaturesAt({3.25, 3.25}).roughness_m, 0.0);
}

}  // namespace
}  // namespace mldm::sim
