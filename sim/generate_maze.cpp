// The maze family (docs/SIMULATOR.md); deterministic in the seed, all free floor connected and
// wide enough for the robot.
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

}  // namespace mldm::sim
