// The subway family (docs/SIMULATOR.md): a grid of large rooms joined by doorways, some
// corners chamfered; deterministic in the seed, all free floor connected.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/generator_kit.h"

namespace mldm::sim {

using namespace generators;

namespace {

struct Doorway {
  bool present = false;
  double lo_m = 0.0;  // along the wall
  double hi_m = 0.0;
};

// Wall rectangles along one wall line from `from_m` to `to_m`, leaving the doorways open.
// `vertical` lines run along y at x in [across0, across1]; horizontal ones along x.
void AddWallWithDoorways(std::vector<Shape>& walls, bool vertical, double across0, double across1, double from_m,
                         double to_m, const std::vector<Doorway>& doorways) {
  double cursor = from_m;
  auto emit = [&](double a, double b) {
    if (b - a < 0.01) return;  // a doorway flush with the end leaves no wall
    walls.push_back(vertical ? Box(across0, a, across1, b) : Box(a, across0, b, across1));
  };
  for (const Doorway& d : doorways) {
    if (!d.present) continue;
    emit(cursor, d.lo_m);
    cursor = d.hi_m;
  }
  emit(cursor, to_m);
}

}  // namespace

ScenarioSpec GenerateSubway(const GeneratorSpec& gen, const std::string& file) {
  const Params params(gen, file);
  params.node().AllowOnly({"rows", "cols", "room_min_m", "room_max_m", "wall_m", "door_min_m", "door_max_m",
                           "extra_door_p", "chamfer_p", "chamfer_min_m", "chamfer_max_m"});
  const int rows = params.Count("rows", 5, 1, 20);
  const int cols = params.Count("cols", 5, 1, 20);
  const double room_min_m = params.Real("room_min_m", 18.0, 6.0, 100.0);
  const double room_max_m = params.Real("room_max_m", 26.0, 6.0, 100.0);
  const double wall_m = params.Real("wall_m", 0.6, 0.1, 3.0);
  const double door_min_m = params.Real("door_min_m", 4.0, 1.5, 50.0);
  const double door_max_m = params.Real("door_max_m", 8.0, 1.5, 50.0);
  const double extra_door_p = params.Real("extra_door_p", 0.3, 0.0, 1.0);
  const double chamfer_p = params.Real("chamfer_p", 0.5, 0.0, 1.0);
  const double chamfer_min_m = params.Real("chamfer_min_m", 2.0, 0.5, 50.0);
  const double chamfer_max_m = params.Real("chamfer_max_m", 5.0, 0.5, 50.0);
  params.RequireOrdered("room_min_m", room_min_m, "room_max_m", room_max_m, "room_min_m must not exceed room_max_m");
  params.RequireOrdered("door_min_m", door_min_m, "door_max_m", door_max_m, "door_min_m must not exceed door_max_m");
  // A doorway keeps at least 1 m of wall on either side, so it never opens into a corner.
  params.RequireOrdered("door_max_m", door_max_m + 2.0, "room_min_m", room_min_m,
                        "room_min_m must be at least door_max_m + 2");
  params.RequireOrdered("chamfer_min_m", chamfer_min_m, "chamfer_max_m", chamfer_max_m,
                        "chamfer_min_m must not exceed chamfer_max_m");
  params.RequireOrdered("chamfer_max_m", 2.0 * chamfer_max_m, "room_min_m", room_min_m,
                        "room_min_m must be at least twice chamfer_max_m");

  Rng rng(gen.seed, "subway");
  const std::vector<double> widths = UniformSizes(rng, cols, room_min_m, room_max_m);
  const std::vector<double> heights = UniformSizes(rng, rows, room_min_m, room_max_m);
  const WallGrid grid(wall_m, widths, heights);

  // vertical_doors[i][r]: doorway through vertical wall line i within row r;
  // horizontal_doors[j][c]: through horizontal wall line j within column c.
  std::vector<std::vector<Doorway>> vertical_doors(cols + 1, std::vector<Doorway>(rows));
  std::vector<std::vector<Doorway>> horizontal_doors(rows + 1, std::vector<Doorway>(cols));

  struct Link {
    int room_a, room_b;
    bool through_vertical_wall;
    int line, span;
  };
  std::vector<Link> links;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (c + 1 < cols) links.push_back({r * cols + c, r * cols + c + 1, true, c + 1, r});
      if (r + 1 < rows) links.push_back({r * cols + c, (r + 1) * cols + c, false, r + 1, c});
    }
  // A random spanning tree (Kruskal over shuffled links) connects every room; extra doors add loops.
  Shuffle(links, rng);
  DisjointSets rooms(static_cast<std::size_t>(rows * cols));
  double free_area_m2 = 0.0;
  for (const Link& link : links) {
    const bool in_tree = rooms.Unite(link.room_a, link.room_b);
    if (!in_tree && !rng.Bernoulli(extra_door_p)) continue;
    const double side0 = link.through_vertical_wall ? grid.CellY0(link.span) : grid.CellX0(link.span);
    const double side1 = link.through_vertical_wall ? grid.CellY1(link.span) : grid.CellX1(link.span);
    const double width = rng.Uniform(door_min_m, door_max_m);
    const double lo = rng.Uniform(side0 + 1.0, side1 - 1.0 - width);
    Doorway& d = link.through_vertical_wall ? vertical_doors[link.line][link.span]
                                            : horizontal_doors[link.line][link.span];
    d = {true, lo, lo + width};
    free_area_m2 += width * wall_m;
  }

  ScenarioSpec spec;
  spec.name = "subway";
  spec.bounds_min = {0.0, 0.0};
  spec.bounds_max = {grid.width_m(), grid.height_m()};
  // Vertical walls run the full height; horizontal ones fill the spans between them, so no
  // two wall rectangles overlap.
  for (int i = 0; i <= cols; ++i)
    AddWallWithDoorways(spec.walls, true, grid.line_x[i], grid.line_x[i] + wall_m, 0.0, grid.height_m(),
                        vertical_doors[i]);
  for (int j = 0; j <= rows; ++j)
    for (int c = 0; c < cols; ++c)
      AddWallWithDoorways(spec.walls, false, grid.line_y[j], grid.line_y[j] + wall_m, grid.CellX0(c),
                          grid.CellX1(c), {horizontal_doors[j][c]});

  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      free_area_m2 += grid.CellArea(r, c);
      // Solid triangles in some corners make the rooms polygonal. A leg along a wall stops
      // 0.5 m short of that wall's doorway and takes at most half the wall, so the room stays
      // convex and every doorway stays fully open.
      for (int corner = 0; corner < 4; ++corner) {
        const int dx = (corner == 0 || corner == 3) ? +1 : -1;  // inward direction along x
        const int dy = (corner < 2) ? +1 : -1;                  // inward direction along y
        const Vec2 at{dx > 0 ? grid.CellX0(c) : grid.CellX1(c), dy > 0 ? grid.CellY0(r) : grid.CellY1(r)};
        const bool wanted = rng.Bernoulli(chamfer_p);
        double leg_x = rng.Uniform(chamfer_min_m, chamfer_max_m);
        double leg_y = rng.Uniform(chamfer_min_m, chamfer_max_m);
        if (!wanted) continue;
        const Doorway& along_x = horizontal_doors[dy > 0 ? r : r + 1][c];
        const Doorway& along_y = vertical_doors[dx > 0 ? c : c + 1][r];
        double room_x = 0.5 * grid.col_width_m[c], room_y = 0.5 * grid.row_height_m[r];
        if (along_x.present) room_x = std::min(room_x, (dx > 0 ? along_x.lo_m - at.x : at.x - along_x.hi_m) - 0.5);
        if (along_y.present) room_y = std::min(room_y, (dy > 0 ? along_y.lo_m - at.y : at.y - along_y.hi_m) - 0.5);
        leg_x = std::min(leg_x, room_x);
        leg_y = std::min(leg_y, room_y);
        if (leg_x < chamfer_min_m || leg_y < chamfer_min_m) continue;
        spec.walls.push_back(CounterClockwise({at, {at.x + dx * leg_x, at.y}, {at.x, at.y + dy * leg_y}}));
        free_area_m2 -= 0.5 * leg_x * leg_y;
      }
    }

  // Start in the middle of a random room: room_min_m / 2 from its walls, and at least
  // room_min_m / 2.9 from a chamfer (legs take at most half of each wall).
  const int start_room = static_cast<int>(rng.Below(static_cast<std::uint64_t>(rows * cols)));
  const Vec2 start = grid.CellCenter(start_room / cols, start_room % cols);
  spec.start = {start.x, start.y, WrapAngle(rng.Uniform(-kPi, kPi))};
  spec.terrain_resolution_m = kTerrainResolution_m;
  spec.terrain_default = {};  // smooth floor everywhere
  spec.stated_free_area_m2 = free_area_m2;
  return spec;
}

}  // namespace mldm::sim
