// The procedural worlds of the paper's three environment families (subway, maze, cave):
// deterministic in the seed, with all free floor connected and wide enough for the robot.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/geometry.h"
#include "sim/input.h"
#include "sim/rng.h"
#include "sim/scenario.h"

namespace mldm::sim {

namespace {

// n sizes drawn uniformly from [lo, hi): the column widths and row heights of a grid world.
std::vector<double> UniformSizes(Rng& rng, int n, double lo, double hi) {
  std::vector<double> sizes(static_cast<std::size_t>(n));
  for (double& v : sizes) v = rng.Uniform(lo, hi);
  return sizes;
}

constexpr double kPi = std::numbers::pi;
constexpr double kTerrainResolution_m = 0.5;
// A drop-off is a large height discontinuity, which the terrain model reads as a 2 m step.
constexpr double kDropOffStep_m = 2.0;

// ---------------------------------------------------------------------------------------------
// Shared helpers

Polygon Box(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

// Every polygon we emit is counter-clockwise (positive signed area).
Polygon CounterClockwise(std::vector<Vec2> points) {
  if (PolygonArea(points) < 0.0) std::reverse(points.begin(), points.end());
  return Polygon{std::move(points)};
}

template <class T>
void Shuffle(std::vector<T>& items, Rng& rng) {
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[rng.Below(i)]);
}

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t count) : parent_(count) {
    for (std::size_t i = 0; i < count; ++i) parent_[i] = i;
  }
  std::size_t Find(std::size_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  // False when a and b were already joined.
  bool Unite(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<std::size_t> parent_;
};

// The family parameters under `generator.params`, each with its default when absent.
class Params {
 public:
  Params(const GeneratorSpec& gen, const std::string& file) : node_(gen.params, file, "generator.params") {}

  const JsonNode& node() const { return node_; }

  double Real(std::string_view key, double fallback, double lo, double hi) const {
    return node_.Has(key) ? node_.At(key).InRange(lo, hi) : fallback;
  }
  int Count(std::string_view key, int fallback, int lo, int hi) const {
    return node_.Has(key) ? static_cast<int>(node_.At(key).Integer(lo, hi)) : fallback;
  }
  // A cross-parameter constraint lo <= hi. The defaults always satisfy it, so one of the two
  // keys was given: blame the second if present, else the first.
  void RequireOrdered(std::string_view lo_key, double lo, std::string_view hi_key, double hi,
                      const std::string& problem) const {
    if (lo <= hi) return;
    if (node_.Has(hi_key)) node_.At(hi_key).Fail(problem);
    if (node_.Has(lo_key)) node_.At(lo_key).Fail(problem);
    node_.Fail(problem);
  }

 private:
  JsonNode node_;
};

// A grid of rectangular cells separated by walls of one thickness, used by the subway (cells
// are rooms) and the maze (cells are corridor pieces). Wall line i runs along x = line_x[i]
// .. line_x[i] + wall_m; cell column c lies between wall lines c and c + 1.
struct WallGrid {
  double wall_m = 0.0;
  std::vector<double> col_width_m;
  std::vector<double> row_height_m;
  std::vector<double> line_x;
  std::vector<double> line_y;

  WallGrid(double wall, std::vector<double> widths, std::vector<double> heights)
      : wall_m(wall), col_width_m(std::move(widths)), row_height_m(std::move(heights)) {
    line_x.push_back(0.0);
    for (double w : col_width_m) line_x.push_back(line_x.back() + wall_m + w);
    line_y.push_back(0.0);
    for (double h : row_height_m) line_y.push_back(line_y.back() + wall_m + h);
  }
  int cols() const { return static_cast<int>(col_width_m.size()); }
  int rows() const { return static_cast<int>(row_height_m.size()); }
  double width_m() const { return line_x.back() + wall_m; }
  double height_m() const { return line_y.back() + wall_m; }
  double CellX0(int c) const { return line_x[c] + wall_m; }
  double CellX1(int c) const { return line_x[c + 1]; }
  double CellY0(int r) const { return line_y[r] + wall_m; }
  double CellY1(int r) const { return line_y[r + 1]; }
  Vec2 CellCenter(int r, int c) const { return {0.5 * (CellX0(c) + CellX1(c)), 0.5 * (CellY0(r) + CellY1(r))}; }
  double CellArea(int r, int c) const { return col_width_m[c] * row_height_m[r]; }
};

// ---------------------------------------------------------------------------------------------
// Subway: a grid of large rooms joined by doorways, some corners chamfered.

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

// ---------------------------------------------------------------------------------------------
// Maze: corridors 2-4 m wide on a non-uniform grid, carved by randomized depth-first search.

ScenarioSpec GenerateMaze(const GeneratorSpec& gen, const std::string& file) {
  const Params params(gen, file);
  params.node().AllowOnly({"rows", "cols", "width_min_m", "width_max_m", "wall_m", "loop_p", "rough_p", "slope_p",
                           "rocks", "dropoffs"});
  const int rows = params.Count("rows", 26, 2, 80);
  const int cols = params.Count("cols", 26, 2, 80);
  const double width_min_m = params.Real("width_min_m", 2.0, 1.5, 20.0);
  const double width_max_m = params.Real("width_max_m", 4.0, 1.5, 20.0);
  const double wall_m = params.Real("wall_m", 0.5, 0.1, 2.0);
  const double loop_p = params.Real("loop_p", 0.08, 0.0, 1.0);
  const double rough_p = params.Real("rough_p", 0.08, 0.0, 1.0);
  const double slope_p = params.Real("slope_p", 0.05, 0.0, 1.0);
  const int rock_count = params.Count("rocks", 8, 0, 1000);
  const int dropoffs = params.Count("dropoffs", 6, 0, 1000);
  params.RequireOrdered("width_min_m", width_min_m, "width_max_m", width_max_m,
                        "width_min_m must not exceed width_max_m");

  Rng rng(gen.seed, "maze");
  const std::vector<double> widths = UniformSizes(rng, cols, width_min_m, width_max_m);
  const std::vector<double> heights = UniformSizes(rng, rows, width_min_m, width_max_m);
  const WallGrid grid(wall_m, widths, heights);
  auto cell_of = [cols](int r, int c) { return r * cols + c; };

  // open_east[cell]: the wall to the east neighbour is gone; open_north likewise.
  const std::size_t cell_count = static_cast<std::size_t>(rows * cols);
  std::vector<char> open_east(cell_count, 0), open_north(cell_count, 0);
  auto set_open = [&](int r, int c, int nr, int nc) {
    if (nr == r) open_east[cell_of(r, std::min(c, nc))] = 1;
    else open_north[cell_of(std::min(r, nr), c)] = 1;
  };

  {  // A perfect maze by randomized depth-first search (iterative, so big mazes don't overflow).
    std::vector<char> visited(cell_count, 0);
    const int first = static_cast<int>(rng.Below(cell_count));
    std::vector<int> stack{first};
    visited[first] = 1;
    while (!stack.empty()) {
      const int cell = stack.back();
      const int r = cell / cols, c = cell % cols;
      std::array<int, 4> next{};
      int next_count = 0;
      const int dr[4] = {0, 0, 1, -1}, dc[4] = {1, -1, 0, 0};
      for (int k = 0; k < 4; ++k) {
        const int nr = r + dr[k], nc = c + dc[k];
        if (nr < 0 || nr >= rows || nc < 0 || nc >= cols || visited[cell_of(nr, nc)]) continue;
        next[next_count++] = cell_of(nr, nc);
      }
      if (next_count == 0) {
        stack.pop_back();
        continue;
      }
      const int chosen = next[rng.Below(static_cast<std::uint64_t>(next_count))];
      set_open(r, c, chosen / cols, chosen % cols);
      visited[chosen] = 1;
      stack.push_back(chosen);
    }
  }
  // Extra openings make junctions and loops, so the maze is not a tree.
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (c + 1 < cols && !open_east[cell_of(r, c)] && rng.Bernoulli(loop_p)) open_east[cell_of(r, c)] = 1;
      if (r + 1 < rows && !open_north[cell_of(r, c)] && rng.Bernoulli(loop_p)) open_north[cell_of(r, c)] = 1;
    }
  auto is_open = [&](int r, int c, int side) {  // side 0 east, 1 west, 2 north, 3 south
    switch (side) {
      case 0: return c + 1 < cols && open_east[cell_of(r, c)] != 0;
      case 1: return c > 0 && open_east[cell_of(r, c - 1)] != 0;
      case 2: return r + 1 < rows && open_north[cell_of(r, c)] != 0;
      default: return r > 0 && open_north[cell_of(r - 1, c)] != 0;
    }
  };

  ScenarioSpec spec;
  spec.name = "maze";
  spec.bounds_min = {0.0, 0.0};
  spec.bounds_max = {grid.width_m(), grid.height_m()};
  double free_area_m2 = 0.0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      free_area_m2 += grid.CellArea(r, c);
      if (is_open(r, c, 0)) free_area_m2 += wall_m * grid.row_height_m[r];
      if (is_open(r, c, 2)) free_area_m2 += wall_m * grid.col_width_m[c];
    }

  // Walls: each vertical line is cut into maximal solid runs (posts at the grid crossings
  // always belong to them); horizontal wall pieces span only between posts, so no overlaps.
  for (int i = 0; i <= cols; ++i) {
    const double x0 = grid.line_x[i], x1 = x0 + wall_m;
    double run_start = grid.line_y[0];
    for (int r = 0; r < rows; ++r) {
      const bool solid = i == 0 || i == cols || !open_east[cell_of(r, i - 1)];
      if (solid) continue;
      spec.walls.push_back(Box(x0, run_start, x1, grid.CellY0(r)));
      run_start = grid.line_y[r + 1];
    }
    spec.walls.push_back(Box(x0, run_start, x1, grid.height_m()));
  }
  for (int j = 0; j <= rows; ++j)
    for (int c = 0; c < cols; ++c) {
      const bool solid = j == 0 || j == rows || !open_north[cell_of(j - 1, c)];
      if (solid) spec.walls.push_back(Box(grid.CellX0(c), grid.line_y[j], grid.CellX1(c), grid.line_y[j] + wall_m));
    }

  // Start in the widest cell (widest column, tallest row), facing one of its openings.
  const int start_c = static_cast<int>(std::max_element(widths.begin(), widths.end()) - widths.begin());
  const int start_r = static_cast<int>(std::max_element(heights.begin(), heights.end()) - heights.begin());
  const Vec2 start = grid.CellCenter(start_r, start_c);
  double start_theta = 0.0;
  for (int side = 3; side >= 0; --side)
    if (is_open(start_r, start_c, side)) start_theta = std::array<double, 4>{0.0, kPi, 0.5 * kPi, -0.5 * kPi}[side];
  spec.start = {start.x, start.y, start_theta};
  const int start_cell = cell_of(start_r, start_c);

  // Drop-offs at the closed far end of some dead ends (cells with a single opening): a
  // lethal band across the far 25-40 % of the cell, so the cell's mouth stays safe floor and
  // nothing beyond a dead end can be cut off.
  std::vector<char> has_dropoff(cell_count, 0);
  std::vector<TerrainRegion> lethal_regions;
  {
    std::vector<int> dead_ends;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        int openings = 0;
        for (int side = 0; side < 4; ++side) openings += is_open(r, c, side) ? 1 : 0;
        if (openings == 1 && cell_of(r, c) != start_cell) dead_ends.push_back(cell_of(r, c));
      }
    Shuffle(dead_ends, rng);
    for (int k = 0; k < dropoffs && k < static_cast<int>(dead_ends.size()); ++k) {
      const int r = dead_ends[k] / cols, c = dead_ends[k] % cols;
      const double x0 = grid.CellX0(c), x1 = grid.CellX1(c), y0 = grid.CellY0(r), y1 = grid.CellY1(r);
      const double fraction = rng.Uniform(0.25, 0.40);
      Polygon band;
      if (is_open(r, c, 0)) band = Box(x0, y0, x0 + fraction * (x1 - x0), y1);        // open east: far end west
      else if (is_open(r, c, 1)) band = Box(x1 - fraction * (x1 - x0), y0, x1, y1);   // open west
      else if (is_open(r, c, 2)) band = Box(x0, y0, x1, y0 + fraction * (y1 - y0));  // open north
      else band = Box(x0, y1 - fraction * (y1 - y0), x1, y1);                         // open south
      TerrainRegion region{band, {}, true};
      region.features.step_m = kDropOffStep_m;
      lethal_regions.push_back(std::move(region));
      has_dropoff[dead_ends[k]] = 1;
    }
  }

  // Rough and sloped cells.
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const bool rough = rng.Bernoulli(rough_p);
      const bool sloped = rng.Bernoulli(slope_p);
      const double roughness_m = rng.Uniform(0.04, 0.10);
      const double slope_rad = rng.Uniform(0.15, 0.35);
      if (cell_of(r, c) == start_cell || !(rough || sloped)) continue;  // the start is on plain floor
      TerrainRegion region{Box(grid.CellX0(c), grid.CellY0(r), grid.CellX1(c), grid.CellY1(r)), {}, false};
      if (rough) region.features.roughness_m = roughness_m;
      if (sloped) region.features.slope_rad = slope_rad;
      spec.terrain.push_back(std::move(region));
    }

  // A few rocks, only in cells wide enough in both directions that 1.5 m (plus 0.1 m slack)
  // stays free between the rock and every side of the cell.
  constexpr double kRockGap_m = 1.5 + 0.1;
  struct RockSite {
    int cell;
    double radius_m;
  };
  std::vector<RockSite> rock_sites;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double radius_m = rng.Uniform(0.2, 0.35);
      const double margin_m = kRockGap_m + radius_m;
      const int cell = cell_of(r, c);
      if (cell != start_cell && !has_dropoff[cell] && grid.col_width_m[c] > 2.0 * margin_m &&
          grid.row_height_m[r] > 2.0 * margin_m)
        rock_sites.push_back({cell, radius_m});
    }
  Shuffle(rock_sites, rng);
  for (int k = 0; k < rock_count && k < static_cast<int>(rock_sites.size()); ++k) {
    const int r = rock_sites[k].cell / cols, c = rock_sites[k].cell % cols;
    const double radius_m = rock_sites[k].radius_m, margin_m = kRockGap_m + radius_m;
    const Vec2 center{rng.Uniform(grid.CellX0(c) + margin_m, grid.CellX1(c) - margin_m),
                      rng.Uniform(grid.CellY0(r) + margin_m, grid.CellY1(r) - margin_m)};
    spec.obstacles.push_back(Circle{center, radius_m});
    free_area_m2 -= kPi * radius_m * radius_m;
  }
  for (auto& region : lethal_regions) spec.terrain.push_back(std::move(region));  // painted last

  spec.terrain_resolution_m = kTerrainResolution_m;
  spec.terrain_default = {};
  spec.stated_free_area_m2 = free_area_m2;
  return spec;
}

// ---------------------------------------------------------------------------------------------
// Cave: irregular chambers joined by meandering passages of varying width, carved on a raster
// whose boundary becomes closed chains.

namespace {

constexpr double kCaveCell_m = 0.25;

// A chamber: a star-shaped blob whose boundary radius is perturbed by angular harmonics.
struct Chamber {
  Vec2 center;
  double radius_m = 0.0;
  std::array<double, 4> amplitude{};  // relative, for harmonics 2..5
  std::array<double, 4> phase{};

  double RadiusAt(double angle) const {
    double scale = 1.0;
    for (std::size_t k = 0; k < amplitude.size(); ++k)
      scale += amplitude[k] * std::cos(static_cast<double>(k + 2) * angle + phase[k]);
    return radius_m * scale;
  }
  double MaxRadius() const {
    double scale = 1.0;
    for (double a : amplitude) scale += a;
    return radius_m * scale;
  }
  // How far p lies inside the chamber (negative outside), measured along the ray from the centre.
  double Clearance(Vec2 p) const {
    const Vec2 d = p - center;
    return RadiusAt(std::atan2(d.y, d.x)) - Norm(d);
  }
};

// A passage: a polyline whose width varies linearly between its vertices.
struct Passage {
  std::vector<Vec2> points;
  std::vector<double> width_m;

  static double SegmentClearance(Vec2 p, Vec2 a, Vec2 b, double width_a, double width_b) {
    const Vec2 e = b - a;
    const double len2 = Dot(e, e);
    const double t = len2 > 0.0 ? std::clamp(Dot(p - a, e) / len2, 0.0, 1.0) : 0.0;
    const double half_width = 0.5 * (width_a + t * (width_b - width_a));
    return half_width - Norm(p - (a + e * t));
  }
  double Clearance(Vec2 p) const {
    double best = -INFINITY;
    for (std::size_t i = 0; i + 1 < points.size(); ++i)
      best = std::max(best, SegmentClearance(p, points[i], points[i + 1], width_m[i], width_m[i + 1]));
    return best;
  }
};

// A polyline from a to b, meandered by midpoint displacement: each level moves every
// segment's midpoint sideways by up to `amplitude` times the segment's length.
std::vector<Vec2> Meander(Vec2 a, Vec2 b, int levels, double amplitude, Rng& rng) {
  std::vector<Vec2> points{a, b};
  for (int level = 0; level < levels; ++level) {
    std::vector<Vec2> finer{points.front()};
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Vec2 e = points[i + 1] - points[i];
      const Vec2 normal{-e.y, e.x};
      finer.push_back(points[i] + e * 0.5 + normal * (amplitude * rng.Uniform(-1.0, 1.0)));
      finer.push_back(points[i + 1]);
    }
    points = std::move(finer);
  }
  return points;
}

// The cave's raster: a value per cell centre, positive inside carved space (the clearance).
struct CaveRaster {
  int n = 0;  // cells per side
  std::vector<double> value;

  explicit CaveRaster(double size_m) : n(static_cast<int>(std::ceil(size_m / kCaveCell_m))) {
    value.assign(static_cast<std::size_t>(n) * n, -1e9);
  }
  std::size_t Index(int i, int j) const { return static_cast<std::size_t>(j) * n + i; }
  static Vec2 Center(int i, int j) { return {(i + 0.5) * kCaveCell_m, (j + 0.5) * kCaveCell_m}; }
  int CellOf(double coordinate) const {
    return std::clamp(static_cast<int>(std::floor(coordinate / kCaveCell_m)), 0, n - 1);
  }
  // Raises every cell in the box [lo, hi] to clearance(p) where that is larger.
  template <class F>
  void Carve(Vec2 lo, Vec2 hi, F&& clearance) {
    const int i0 = CellOf(lo.x), i1 = CellOf(hi.x), j0 = CellOf(lo.y), j1 = CellOf(hi.y);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        double& v = value[Index(i, j)];
        v = std::max(v, clearance(Center(i, j)));
      }
  }
};

// Marching squares over the cell centres: the boundary of the cells with value > 0, as closed
// loops with the free space on their left (outer boundaries counter-clockwise, holes
// clockwise). Crossings are placed by linear interpolation, kept 5 % away from the cell
// centres so that consecutive points are at least 0.017 m apart. Every segment lies inside
// its own square and the two segments of a saddle lie on either side of a chord, so the raw
// loops are simple and never cross each other.
std::vector<std::vector<Vec2>> TraceContours(const CaveRaster& raster) {
  const int n = raster.n;
  auto free_at = [&](int i, int j) { return raster.value[raster.Index(i, j)] > 0.0; };
  // Edge ids: 2 * node for the edge to the right of a node, 2 * node + 1 for the edge above it.
  auto horizontal = [n](int i, int j) { return 2 * (j * n + i); };
  auto vertical = [n](int i, int j) { return 2 * (j * n + i) + 1; };
  auto edge_point = [&](int edge) {
    const int node = edge / 2, i = node % n, j = node / n;
    const int i2 = (edge % 2 == 0) ? i + 1 : i, j2 = (edge % 2 == 0) ? j : j + 1;
    const double va = raster.value[raster.Index(i, j)], vb = raster.value[raster.Index(i2, j2)];
    const double t = std::clamp(va / (va - vb), 0.05, 0.95);
    return CaveRaster::Center(i, j) + (CaveRaster::Center(i2, j2) - CaveRaster::Center(i, j)) * t;
  };
  std::vector<int> next(static_cast<std::size_t>(2) * n * n, -1);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      // Corners counter-clockwise from bottom-left; edge k joins corner k and corner k + 1.
      const std::array<std::pair<int, int>, 4> corner{{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      const std::array<int, 4> edge{horizontal(i, j), vertical(i + 1, j), horizontal(i, j + 1), vertical(i, j)};
      std::array<bool, 4> is_free{};
      int free_count = 0;
      for (int k = 0; k < 4; ++k) {
        is_free[k] = free_at(corner[k].first, corner[k].second);
        free_count += is_free[k] ? 1 : 0;
      }
      if (free_count == 0 || free_count == 4) continue;
      // Corners to cut off: each such corner gets the segment between its two edges.
      std::array<int, 2> cut{-1, -1};
      int cut_count = 0;
      if (free_count == 2 && is_free[0] == is_free[2]) {  // saddle
        double mean = 0.0;
        for (int k = 0; k < 4; ++k) mean += std::max(raster.value[raster.Index(corner[k].first, corner[k].second)], -1.0);
        const bool center_free = mean > 0.0;
        for (int k = 0; k < 4; ++k)
          if (is_free[k] != center_free) cut[cut_count++] = k;
      } else if (free_count == 2) {  // a straight cut: the two edges whose ends differ
        std::array<int, 2> crossing{};
        int m = 0;
        for (int k = 0; k < 4; ++k)
          if (is_free[k] != is_free[(k + 1) % 4]) crossing[m++] = edge[k];
        Vec2 p = edge_point(crossing[0]), q = edge_point(crossing[1]);
        const Vec2 test = CaveRaster::Center(i, j);  // corner 0, strictly to one side
        bool forward = (Cross(q - p, test - p) > 0.0) == is_free[0];
        if (forward) next[crossing[0]] = crossing[1];
        else next[crossing[1]] = crossing[0];
        continue;
      } else {  // one corner differs from the other three
        for (int k = 0; k < 4; ++k) {
          int same = 0;
          for (int o = 0; o < 4; ++o) same += is_free[o] == is_free[k] ? 1 : 0;
          if (same == 1) cut[cut_count++] = k;
        }
      }
      for (int c = 0; c < cut_count; ++c) {
        const int k = cut[c];
        const int e1 = edge[k], e2 = edge[(k + 3) % 4];  // the edges meeting at corner k
        const Vec2 p = edge_point(e1), q = edge_point(e2);
        const Vec2 test = CaveRaster::Center(corner[k].first, corner[k].second);
        const bool forward = (Cross(q - p, test - p) > 0.0) == is_free[k];
        if (forward) next[e1] = e2;
        else next[e2] = e1;
      }
    }
  std::vector<std::vector<Vec2>> loops;
  std::vector<char> done(next.size(), 0);
  for (std::size_t e0 = 0; e0 < next.size(); ++e0) {
    if (next[e0] < 0 || done[e0]) continue;
    std::vector<Vec2> loop;
    for (int e = static_cast<int>(e0); e >= 0 && !done[e]; e = next[e]) {
      done[e] = 1;
      loop.push_back(edge_point(e));
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

// How far a simplified loop may stray from the raw one: into rock (to the right of the
// loop, whose free side is on its left) and into free space. Straying into free space is held
// small so that simplification never narrows a passage noticeably.
struct Tolerance {
  double into_rock_m;
  double into_free_m;
};

// Douglas-Peucker on a closed loop, anchored at point 0 and the point farthest from it, with
// the one-sided tolerance above. Loops that would collapse below four points keep their
// raster shape.
std::vector<Vec2> SimplifyLoop(const std::vector<Vec2>& loop, Tolerance tolerance) {
  const std::size_t m = loop.size();
  if (tolerance.into_rock_m <= 0.0 || tolerance.into_free_m <= 0.0 || m < 8) return loop;
  std::size_t far = 0;
  for (std::size_t k = 1; k < m; ++k)
    if (Norm(loop[k] - loop[0]) > Norm(loop[far] - loop[0])) far = k;
  std::vector<char> keep(m, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, far}, {far, m}};  // index m is point 0
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a < 2) continue;
    const Segment chord{loop[a % m], loop[b % m]};
    std::size_t worst = a;
    double worst_ratio = -1.0;
    for (std::size_t k = a + 1; k < b; ++k) {
      // A raw point left of the chord (on the free side) means the chord runs through rock.
      const bool chord_in_rock = Cross(chord.b - chord.a, loop[k] - chord.a) >= 0.0;
      const double ratio = PointSegmentDistance(loop[k], chord) /
                           (chord_in_rock ? tolerance.into_rock_m : tolerance.into_free_m);
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = k;
      }
    }
    if (worst_ratio <= 1.0) continue;
    keep[worst] = 1;
    stack.push_back({a, worst});
    stack.push_back({worst, b});
  }
  std::vector<Vec2> out;
  for (std::size_t k = 0; k < m; ++k) {
    if (!keep[k]) continue;
    if (!out.empty() && Norm(loop[k] - out.back()) < 0.01) continue;
    out.push_back(loop[k]);
  }
  while (out.size() > 1 && Norm(out.back() - out.front()) < 0.01) out.pop_back();
  if (out.size() < 4) return loop;
  return out;
}

bool SegmentsTouch(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto within = [](Vec2 p, Vec2 q, Vec2 r) {  // r on segment pq, given the three are collinear
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && within(a, b, c)) || (d2 == 0 && within(a, b, d)) || (d3 == 0 && within(c, d, a)) ||
         (d4 == 0 && within(c, d, b));
}

// Which loops cross or touch another loop, or themselves away from neighbouring edges.
std::vector<char> CrossingLoops(const std::vector<std::vector<Vec2>>& loops, double size_m) {
  constexpr double kBucket_m = 2.0;
  const int buckets = static_cast<int>(std::ceil(size_m / kBucket_m)) + 1;
  struct Edge {
    std::size_t loop, index;
  };
  std::vector<std::vector<Edge>> grid(static_cast<std::size_t>(buckets) * buckets);
  auto bucket_of = [&](double v) { return std::clamp(static_cast<int>(std::floor(v / kBucket_m)), 0, buckets - 1); };
  for (std::size_t l = 0; l < loops.size(); ++l)
    for (std::size_t k = 0; k < loops[l].size(); ++k) {
      const Vec2 a = loops[l][k], b = loops[l][(k + 1) % loops[l].size()];
      for (int by = bucket_of(std::min(a.y, b.y)); by <= bucket_of(std::max(a.y, b.y)); ++by)
        for (int bx = bucket_of(std::min(a.x, b.x)); bx <= bucket_of(std::max(a.x, b.x)); ++bx)
          grid[static_cast<std::size_t>(by) * buckets + bx].push_back({l, k});
    }
  std::vector<char> crossing(loops.size(), 0);
  for (const auto& bucket : grid)
    for (std::size_t s = 0; s < bucket.size(); ++s)
      for (std::size_t t = s + 1; t < bucket.size(); ++t) {
        const Edge e = bucket[s], f = bucket[t];
        const std::size_t m = loops[e.loop].size();
        if (e.loop == f.loop && (e.index == f.index || (e.index + 1) % m == f.index || (f.index + 1) % m == e.index))
          continue;  // the same edge or neighbours sharing a vertex
        const auto& le = loops[e.loop];
        const auto& lf = loops[f.loop];
        if (SegmentsTouch(le[e.index], le[(e.index + 1) % m], lf[f.index], lf[(f.index + 1) % lf.size()]))
          crossing[e.loop] = crossing[f.loop] = 1;
      }
  return crossing;
}

// A convex polygon around `center`: n points on a circle of `radius_m` at jittered angles,
// squashed along a random axis (an affine map keeps it convex).
Polygon ConvexBlob(Vec2 center, double radius_m, int n, Rng& rng) {
  const double spacing = 2.0 * kPi / n;
  const double start = rng.Uniform(0.0, 2.0 * kPi);
  const double squash = rng.Uniform(0.7, 1.0);
  const double axis = rng.Uniform(0.0, kPi);
  const double ca = std::cos(axis), sa = std::sin(axis);
  std::vector<Vec2> points;
  for (int k = 0; k < n; ++k) {
    const double angle = start + spacing * (k + rng.Uniform(-0.3, 0.3));
    Vec2 local = Rotate({radius_m * std::cos(angle), radius_m * std::sin(angle)}, ca, -sa);
    local.y *= squash;
    points.push_back(center + Rotate(local, ca, sa));
  }
  return CounterClockwise(std::move(points));
}

}  // namespace

ScenarioSpec GenerateCave(const GeneratorSpec& gen, const std::string& file) {
  const Params params(gen, file);
  params.node().AllowOnly({"size_m", "chambers", "chamber_min_m", "chamber_max_m", "extra_links", "passage_min_m",
                           "passage_max_m", "spurs", "rocks", "slopes", "rough_patches", "dropoffs"});
  const double size_m = params.Real("size_m", 160.0, 60.0, 400.0);
  const int chamber_count = params.Count("chambers", 22, 2, 200);
  const double chamber_min_m = params.Real("chamber_min_m", 7.0, 3.0, 40.0);
  const double chamber_max_m = params.Real("chamber_max_m", 13.0, 3.0, 40.0);
  const int extra_links = params.Count("extra_links", 3, 0, 200);
  const double passage_min_m = params.Real("passage_min_m", 1.6, 1.6, 10.0);
  const double passage_max_m = params.Real("passage_max_m", 4.5, 1.6, 10.0);
  const int spur_count = params.Count("spurs", 8, 0, 100);
  const int rock_count = params.Count("rocks", 20, 0, 500);
  const int slope_count = params.Count("slopes", 10, 0, 500);
  const int rough_count = params.Count("rough_patches", 12, 0, 500);
  const int dropoff_count = params.Count("dropoffs", 5, 0, 100);
  params.RequireOrdered("chamber_min_m", chamber_min_m, "chamber_max_m", chamber_max_m,
                        "chamber_min_m must not exceed chamber_max_m");
  params.RequireOrdered("passage_min_m", passage_min_m, "passage_max_m", passage_max_m,
                        "passage_min_m must not exceed passage_max_m");
  params.RequireOrdered("chamber_max_m", 4.0 * chamber_max_m + 20.0, "size_m", size_m,
                        "size_m must be at least 4 * chamber_max_m + 20");

  Rng rng(gen.seed, "cave");
  constexpr double kEdgeMargin_m = 3.0;  // solid rock between the carved space and the bounds
  // Harmonic k has a relative amplitude of at most kHarmonicScale / k: the boundary radius
  // stays within 31 % of the mean, so every chamber is a wide star-shaped blob.
  constexpr double kHarmonicScale = 0.24;

  // Chambers on a jittered grid of slots (spread over the whole cave), radius drawn per
  // chamber; a candidate keeps a 3 m rock gap to earlier chambers when it can.
  const int slots_per_side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(chamber_count))));
  const double slot_m = (size_m - 2.0 * kEdgeMargin_m) / slots_per_side;
  std::vector<int> slots(static_cast<std::size_t>(slots_per_side * slots_per_side));
  for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = static_cast<int>(k);
  Shuffle(slots, rng);
  std::vector<Chamber> chambers;
  for (int k = 0; k < chamber_count; ++k) {
    Chamber chamber;
    chamber.radius_m = rng.Uniform(chamber_min_m, chamber_max_m);
    for (std::size_t h = 0; h < chamber.amplitude.size(); ++h) {
      chamber.amplitude[h] = rng.Uniform(0.0, kHarmonicScale) / static_cast<double>(h + 2);
      chamber.phase[h] = rng.Uniform(0.0, 2.0 * kPi);
    }
    const double reach_m = chamber.MaxRadius() + kEdgeMargin_m + 1.0;
    const Vec2 slot_center{kEdgeMargin_m + (slots[k] % slots_per_side + 0.5) * slot_m,
                           kEdgeMargin_m + (slots[k] / slots_per_side + 0.5) * slot_m};
    double best_gap_m = -INFINITY;
    for (int attempt = 0; attempt < 30 && best_gap_m < 3.0; ++attempt) {
      Vec2 c = slot_center + Vec2{rng.Uniform(-0.35, 0.35), rng.Uniform(-0.35, 0.35)} * slot_m;
      c = {std::clamp(c.x, reach_m, size_m - reach_m), std::clamp(c.y, reach_m, size_m - reach_m)};
      double gap_m = INFINITY;
      for (const Chamber& other : chambers) gap_m = std::min(gap_m, Norm(c - other.center) - other.radius_m - chamber.radius_m);
      if (gap_m > best_gap_m) {
        best_gap_m = gap_m;
        chamber.center = c;
      }
    }
    chambers.push_back(chamber);
  }

  // Passages: a random spanning tree over the chambers (Kruskal on distances scaled by a random
  // factor, so mostly near neighbours) plus a few extra links between near chambers (loops).
  struct Link {
    std::size_t a, b;
    double weight;
  };
  std::vector<Link> links;
  for (std::size_t a = 0; a < chambers.size(); ++a)
    for (std::size_t b = a + 1; b < chambers.size(); ++b)
      links.push_back({a, b, Norm(chambers[a].center - chambers[b].center) * rng.Uniform(0.85, 1.2)});
  std::stable_sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.weight < y.weight; });
  DisjointSets joined(chambers.size());
  std::vector<Link> chosen, spare;
  for (const Link& link : links) {
    if (joined.Unite(link.a, link.b)) chosen.push_back(link);
    else if (link.weight < 1.6 * slot_m) spare.push_back(link);
  }
  Shuffle(spare, rng);
  for (int k = 0; k < extra_links && k < static_cast<int>(spare.size()); ++k) chosen.push_back(spare[k]);

  const double vertex_margin_m = kEdgeMargin_m + 0.5 * passage_max_m + 1.0;
  auto clamp_inside = [&](Vec2 p) {
    return Vec2{std::clamp(p.x, vertex_margin_m, size_m - vertex_margin_m),
                std::clamp(p.y, vertex_margin_m, size_m - vertex_margin_m)};
  };
  std::vector<Passage> passages;
  for (const Link& link : chosen) {
    Passage passage;
    passage.points = Meander(chambers[link.a].center, chambers[link.b].center, 4, 0.22, rng);
    for (Vec2& p : passage.points) p = clamp_inside(p);
    // Width: four random control values interpolated along the passage; one passage in
    // three is pinched to the minimum width near its middle (a narrow passage).
    std::array<double, 4> control{};
    for (double& w : control) w = rng.Uniform(passage_min_m, passage_max_m);
    if (rng.Bernoulli(0.35)) control[1 + rng.Below(2)] = passage_min_m;
    const std::size_t count = passage.points.size();
    for (std::size_t k = 0; k < count; ++k) {
      const double s = 3.0 * static_cast<double>(k) / static_cast<double>(count - 1);
      const std::size_t seg = std::min<std::size_t>(static_cast<std::size_t>(s), 2);
      const double t = s - static_cast<double>(seg);
      passage.width_m.push_back(control[seg] + t * (control[seg + 1] - control[seg]));
    }
    passages.push_back(std::move(passage));
  }

  // Dead-end spurs 8-20 m long leaving a chamber; a spur is kept only where, once outside its
  // chamber, it stays at least 1 m clear of all other carved space (so it really ends).
  for (int spur = 0, attempt = 0; spur < spur_count && attempt < 40 * spur_count; ++attempt) {
    const std::size_t origin = rng.Below(chambers.size());
    const Chamber& home = chambers[origin];
    const double angle = rng.Uniform(-kPi, kPi);
    const Vec2 dir{std::cos(angle), std::sin(angle)};
    const double length_m = rng.Uniform(8.0, 20.0);
    const double rim_m = home.RadiusAt(angle);
    Passage candidate;
    candidate.points = Meander(home.center + dir * (0.5 * rim_m), home.center + dir * (rim_m + length_m), 3, 0.15, rng);
    const double width0 = rng.Uniform(passage_min_m, passage_max_m);
    const double width1 = rng.Uniform(passage_min_m, 0.5 * (passage_min_m + passage_max_m));
    for (std::size_t k = 0; k < candidate.points.size(); ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(candidate.points.size() - 1);
      candidate.width_m.push_back(width0 + t * (width1 - width0));
    }
    bool ok = true, outside = false;
    for (std::size_t k = 0; ok && k + 1 < candidate.points.size(); ++k) {
      const Vec2 a = candidate.points[k], b = candidate.points[k + 1];
      const int samples = std::max(1, static_cast<int>(std::ceil(Norm(b - a) / 0.5)));
      for (int s = 0; ok && s <= samples; ++s) {
        const double t = static_cast<double>(s) / samples;
        const Vec2 p = a + (b - a) * t;
        const double half_width = 0.5 * (candidate.width_m[k] + t * (candidate.width_m[k + 1] - candidate.width_m[k]));
        if (p.x < vertex_margin_m || p.y < vertex_margin_m || p.x > size_m - vertex_margin_m ||
            p.y > size_m - vertex_margin_m) {
          ok = false;
          break;
        }
        const double home_clearance = home.Clearance(p) + half_width;
        if (!outside) {
          outside = home_clearance < -1.0;
          if (!outside) continue;
        }
        if (home_clearance >= -1.0) ok = false;
        for (std::size_t c = 0; ok && c < chambers.size(); ++c)
          if (c != origin && chambers[c].Clearance(p) + half_width >= -1.0) ok = false;
        for (std::size_t q = 0; ok && q < passages.size(); ++q)
          if (passages[q].Clearance(p) + half_width >= -1.0) ok = false;
      }
    }
    if (!ok || !outside) continue;
    passages.push_back(std::move(candidate));
    ++spur;
  }

  // Carve the raster. Boxes are padded by a cell so that every solid neighbour of a free
  // cell has its true (negative) clearance for the contour interpolation.
  CaveRaster raster(size_m);
  for (const Chamber& chamber : chambers) {
    const double reach_m = chamber.MaxRadius() + 2.0 * kCaveCell_m;
    raster.Carve(chamber.center - Vec2{reach_m, reach_m}, chamber.center + Vec2{reach_m, reach_m},
                 [&](Vec2 p) { return chamber.Clearance(p); });
  }
  for (const Passage& passage : passages)
    for (std::size_t k = 0; k + 1 < passage.points.size(); ++k) {
      const Vec2 a = passage.points[k], b = passage.points[k + 1];
      const double wa = passage.width_m[k], wb = passage.width_m[k + 1];
      const double reach_m = 0.5 * std::max(wa, wb) + 2.0 * kCaveCell_m;
      raster.Carve({std::min(a.x, b.x) - reach_m, std::min(a.y, b.y) - reach_m},
                   {std::max(a.x, b.x) + reach_m, std::max(a.y, b.y) + reach_m},
                   [&](Vec2 p) { return Passage::SegmentClearance(p, a, b, wa, wb); });
    }

  // Keep only the free cells connected (4-neighbours) to the start, the centre of chamber 0;
  // the rest becomes rock.
  const Vec2 start = chambers[0].center;
  const int n = raster.n;
  std::vector<char> kept(raster.value.size(), 0);
  std::vector<std::size_t> kept_cells;
  {
    const std::size_t seed_cell = raster.Index(raster.CellOf(start.x), raster.CellOf(start.y));
    std::vector<std::size_t> stack{seed_cell};
    kept[seed_cell] = 1;
    while (!stack.empty()) {
      const std::size_t cell = stack.back();
      stack.pop_back();
      kept_cells.push_back(cell);
      const int i = static_cast<int>(cell % n), j = static_cast<int>(cell / n);
      const std::array<std::pair<int, int>, 4> around{{{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}}};
      for (const auto& [ni, nj] : around) {
        if (ni < 0 || nj < 0 || ni >= n || nj >= n) continue;
        const std::size_t other = raster.Index(ni, nj);
        if (kept[other] || raster.value[other] <= 0.0) continue;
        kept[other] = 1;
        stack.push_back(other);
      }
    }
    for (std::size_t k = 0; k < raster.value.size(); ++k)
      if (!kept[k] && raster.value[k] > 0.0) raster.value[k] = -0.01;
    std::sort(kept_cells.begin(), kept_cells.end());  // a stable order for sampling
  }
  double free_area_m2 = static_cast<double>(kept_cells.size()) * kCaveCell_m * kCaveCell_m;

  ScenarioSpec spec;
  spec.name = "cave";
  spec.bounds_min = {0.0, 0.0};
  spec.bounds_max = {size_m, size_m};
  spec.start = {start.x, start.y, WrapAngle(rng.Uniform(-kPi, kPi))};

  {  // The free region's boundary as closed chains: simplified where that keeps every loop
     // simple and apart from the others, else less simplified, down to the raw raster contour.
    const std::vector<std::vector<Vec2>> raw = TraceContours(raster);
    constexpr std::array<Tolerance, 3> kTolerance{{{0.15, 0.03}, {0.05, 0.015}, {0.0, 0.0}}};
    std::vector<int> level(raw.size(), 0);
    std::vector<std::vector<Vec2>> loops(raw.size());
    for (std::size_t l = 0; l < raw.size(); ++l) loops[l] = SimplifyLoop(raw[l], kTolerance[0]);
    for (int round = 0; round < 4; ++round) {
      const std::vector<char> crossing = CrossingLoops(loops, size_m);
      bool any = false;
      for (std::size_t l = 0; l < loops.size(); ++l) {
        if (!crossing[l] || level[l] + 1 >= static_cast<int>(kTolerance.size())) continue;
        any = true;
        loops[l] = SimplifyLoop(raw[l], kTolerance[++level[l]]);
      }
      if (!any) break;
    }
    for (auto& loop : loops) spec.walls.push_back(Chain{std::move(loop), true});
  }

  // A disc is clear when every cell centre within it is kept free space.
  auto disc_is_free = [&](Vec2 c, double radius_m) {
    const int i0 = raster.CellOf(c.x - radius_m), i1 = raster.CellOf(c.x + radius_m);
    const int j0 = raster.CellOf(c.y - radius_m), j1 = raster.CellOf(c.y + radius_m);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (Norm(CaveRaster::Center(i, j) - c) <= radius_m && !kept[raster.Index(i, j)]) return false;
    return true;
  };
  auto sample_free_point = [&]() {
    const std::size_t cell = kept_cells[rng.Below(kept_cells.size())];
    return CaveRaster::Center(static_cast<int>(cell % n), static_cast<int>(cell / n));
  };

  // Slopes (circles) and rough patches (convex blobs) on free floor, none over the start.
  for (int k = 0, attempt = 0; k < slope_count && attempt < 20 * slope_count; ++attempt) {
    const Vec2 c = sample_free_point();
    const double radius_m = rng.Uniform(2.0, 6.0);
    const double slope_rad = rng.Uniform(0.1, 0.4);
    if (Norm(c - start) < radius_m + 1.0) continue;
    TerrainRegion region{Circle{c, radius_m}, {}, false};
    region.features.slope_rad = slope_rad;
    spec.terrain.push_back(std::move(region));
    ++k;
  }
  for (int k = 0, attempt = 0; k < rough_count && attempt < 20 * rough_count; ++attempt) {
    const Vec2 c = sample_free_point();
    const double radius_m = rng.Uniform(1.5, 4.0);
    const double roughness_m = rng.Uniform(0.03, 0.12);
    const int corners = 5 + static_cast<int>(rng.Below(3));
    Polygon patch = ConvexBlob(c, radius_m, corners, rng);
    if (Norm(c - start) < radius_m + 1.0) continue;
    TerrainRegion region{std::move(patch), {}, false};
    region.features.roughness_m = roughness_m;
    spec.terrain.push_back(std::move(region));
    ++k;
  }

  // Drop-offs: bands a few m2 in size along a chamber's rim, reaching from 1-1.8 m inside
  // the wall into the rock. Chambers are star-shaped about their centres, so the floor behind
  // such a band is the band itself and nothing is cut off; the band keeps 1 m from every
  // passage and every other chamber, and 3 m from the start.
  struct DropOff {
    Vec2 center;
    double radius_m;
  };
  std::vector<DropOff> dropoffs;
  for (int attempt = 0; static_cast<int>(dropoffs.size()) < dropoff_count && attempt < 60 * dropoff_count;
       ++attempt) {
    const std::size_t home = rng.Below(chambers.size());
    const Chamber& chamber = chambers[home];
    const double angle = rng.Uniform(-kPi, kPi);
    const double arc_m = rng.Uniform(1.8, 3.2);
    const double depth_m = rng.Uniform(1.0, 1.8);
    const double half_angle = 0.5 * arc_m / chamber.RadiusAt(angle);
    std::vector<Vec2> outer, inner, rim;
    for (int s = -1; s <= 1; ++s) {
      const double a = angle + s * half_angle;
      const Vec2 u{std::cos(a), std::sin(a)};
      const double r = chamber.RadiusAt(a);
      outer.push_back(chamber.center + u * (r + 0.6));
      inner.push_back(chamber.center + u * (r - depth_m));
      rim.push_back(chamber.center + u * r);
    }
    bool ok = chamber.RadiusAt(angle) - depth_m > 0.5 * chamber.RadiusAt(angle);
    std::vector<Vec2> probes = outer;
    probes.insert(probes.end(), inner.begin(), inner.end());
    probes.insert(probes.end(), rim.begin(), rim.end());
    Vec2 centroid{};
    for (Vec2 p : probes) centroid += p * (1.0 / static_cast<double>(probes.size()));
    for (Vec2 p : probes) {
      if (!ok) break;
      if (Norm(p - start) < 3.5) ok = false;
      for (std::size_t c = 0; ok && c < chambers.size(); ++c)
        if (c != home && chambers[c].Clearance(p) >= -1.0) ok = false;
      for (std::size_t q = 0; ok && q < passages.size(); ++q)
        if (passages[q].Clearance(p) >= -1.0) ok = false;
    }
    double radius_m = 0.0;
    for (Vec2 p : probes) radius_m = std::max(radius_m, Norm(p - centroid));
    for (const DropOff& other : dropoffs)
      if (Norm(other.center - centroid) < other.radius_m + radius_m + 2.0) ok = false;
    if (!ok) continue;
    dropoffs.push_back({centroid, radius_m});
    TerrainRegion region{CounterClockwise({outer[0], outer[1], outer[2], inner[2], inner[1], inner[0]}), {}, true};
    region.features.step_m = kDropOffStep_m;
    spec.terrain.push_back(std::move(region));  // after slopes and rough patches: painted last
  }

  // Rocks in chambers, each with 1.5 m of free floor all around it (to the walls, to other
  // rocks and to drop-offs) and 3 m from the start. The disc test adds 0.35 m for the raster
  // and the contour simplification.
  constexpr double kRockClearance_m = 1.5;
  struct Rock {
    Vec2 center;
    double radius_m;
  };
  std::vector<Rock> rocks;
  for (int attempt = 0; static_cast<int>(rocks.size()) < rock_count && attempt < 30 * rock_count; ++attempt) {
    const Chamber& chamber = chambers[rng.Below(chambers.size())];
    const double angle = rng.Uniform(-kPi, kPi);
    const Vec2 c = chamber.center + Vec2{std::cos(angle), std::sin(angle)} *
                                        (rng.Uniform(0.0, 0.75) * chamber.RadiusAt(angle));
    const double radius_m = rng.Uniform(0.4, 1.0);
    const int corners = 5 + static_cast<int>(rng.Below(3));
    Polygon rock = ConvexBlob(c, radius_m, corners, rng);
    bool ok = Norm(c - start) >= radius_m + 3.0 && disc_is_free(c, radius_m + kRockClearance_m + 0.35);
    for (const Rock& other : rocks)
      ok = ok && Norm(other.center - c) >= other.radius_m + radius_m + kRockClearance_m + 0.1;
    for (const DropOff& d : dropoffs) ok = ok && Norm(d.center - c) >= d.radius_m + radius_m + kRockClearance_m;
    if (!ok) continue;
    rocks.push_back({c, radius_m});
    free_area_m2 -= PolygonArea(rock.points);
    spec.obstacles.push_back(std::move(rock));
  }

  spec.terrain_resolution_m = kTerrainResolution_m;
  spec.terrain_default = {0.0, 0.0, 0.02};  // natural rock floor: slightly rough everywhere
  spec.stated_free_area_m2 = free_area_m2;
  return spec;
}

}  // namespace mldm::sim
