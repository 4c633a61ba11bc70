#include "planner/frontier.h"

#include <algorithm>
#include <cmath>

namespace mldm::planner {

namespace {

bool IsFrontierCell(const RobotMap& map, int x, int y, bool map_source) {
  if (map.State(x, y) != CellState::kFree || (!map_source && !map.Seen(x, y))) return false;
  const sim::GridSpec& g = map.grid();
  constexpr int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int nx = x + kDx[k], ny = y + kDy[k];
    if (!g.Contains(nx, ny)) continue;
    const CellState s = map.State(nx, ny);
    if (map_source ? s == CellState::kUnknown : (!map.Seen(nx, ny) && s != CellState::kOccupied)) return true;
  }
  return false;
}

// True when the straight line between cell centres a and b crosses no occupied cell.
bool InView(const RobotMap& map, int ax, int ay, int bx, int by) {
  const int n = std::max(std::abs(bx - ax), std::abs(by - ay));
  for (int k = 1; k < n; ++k) {
    const int x = ax + static_cast<int>(std::lround(static_cast<double>(bx - ax) * k / n));
    const int y = ay + static_cast<int>(std::lround(static_cast<double>(by - ay) * k / n));
    if (map.State(x, y) == CellState::kOccupied) return false;
  }
  return true;
}

}  // namespace

// Uncovered, unoccupied area within the radius of p and in view of it: what the robot could
// cover from there. Without the view test, the unknown inside and behind walls would count.
double ViewGain(const RobotMap& map, sim::Vec2 p, double radius_m, bool unknown_only) {
  const sim::GridSpec& g = map.grid();
  const int r = static_cast<int>(std::ceil(radius_m / g.resolution_m));
  const int cx = g.CellX(p.x), cy = g.CellY(p.y);
  int unknown = 0;
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x) {
      if (!g.Contains(x, y)) continue;
      const sim::Vec2 c = g.Center(x, y);
      if (sim::Norm(c - p) > radius_m || map.State(x, y) == CellState::kOccupied) continue;
      if (unknown_only ? map.State(x, y) != CellState::kUnknown : map.Seen(x, y)) continue;
      if (InView(map, cx, cy, x, y)) ++unknown;
    }
  return unknown * g.CellArea();
}


std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params) {
  const sim::GridSpec& g = map.grid();
  return ExtractFrontiers(map, params, g.origin, g.origin + sim::Vec2{g.nx * g.resolution_m, g.ny * g.resolution_m});
}

std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params, sim::Vec2 lo, sim::Vec2 hi) {
  const sim::GridSpec& g = map.grid();
  const int x0 = std::max(0, g.CellX(lo.x)), x1 = std::min(g.nx - 1, g.CellX(hi.x));
  const int y0 = std::max(0, g.CellY(lo.y)), y1 = std::min(g.ny - 1, g.CellY(hi.y));
  const int wx = x1 - x0 + 1, wy = y1 - y0 + 1;
  std::vector<Frontier> out;
  if (wx <= 0 || wy <= 0) return out;
  const bool map_source = params.source == "map";
  // 0: not a frontier cell, 1: frontier cell not yet clustered, 2: clustered.
  std::vector<std::uint8_t> mark(static_cast<std::size_t>(wx) * wy, 0);
  // A frontier cell is free, so blocks the map has never observed hold none.
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      if (!map.BlockTouched(x, y)) {
        x |= RobotMap::kBlock - 1;  // on to the next block
        continue;
      }
      mark[static_cast<std::size_t>(y - y0) * wx + (x - x0)] = IsFrontierCell(map, x, y, map_source);
    }
  const int max_extent_cells = std::max(1, static_cast<int>(params.max_extent_m / g.resolution_m));
  std::vector<std::pair<int, int>> cluster, stack;
  for (int sy = 0; sy < wy; ++sy)
    for (int sx = 0; sx < wx; ++sx) {
      if (mark[static_cast<std::size_t>(sy) * wx + sx] != 1) continue;
      // Grow a cluster by 8-connectivity, but only within max_extent of its seed: a long
      // frontier becomes several.
      cluster.clear();
      stack.assign(1, {sx, sy});
      mark[static_cast<std::size_t>(sy) * wx + sx] = 2;
      while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        cluster.emplace_back(x, y);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= wx || ny >= wy) continue;
            if (std::abs(nx - sx) > max_extent_cells || std::abs(ny - sy) > max_extent_cells) continue;
            auto& m = mark[static_cast<std::size_t>(ny) * wx + nx];
            if (m != 1) continue;
            m = 2;
            stack.emplace_back(nx, ny);
          }
      }
      if (static_cast<int>(cluster.size()) < params.min_cells) continue;
      sim::Vec2 sum;
      for (const auto& [x, y] : cluster) sum += g.Center(x + x0, y + y0);
      Frontier f;
      f.cells = static_cast<int>(cluster.size());
      f.centroid = sum * (1.0 / f.cells);
      double best = INFINITY;
      for (const auto& [x, y] : cluster) {
        const sim::Vec2 c = g.Center(x + x0, y + y0);
        const double d = sim::Norm(c - f.centroid);
        if (d < best) {
          best = d;
          f.goal = c;
        }
      }
      f.unknown_m2 = ViewGain(map, f.goal, params.gain_radius_m, map_source);
      out.push_back(f);
    }
  return out;
}

}  // namespace mldm::planner
