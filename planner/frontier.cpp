#include "planner/frontier.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace mldm::planner {

namespace {

// The frontier rule on one cell: free (and, for coverage frontiers, seen), with a 4-neighbour on
// the map that is unknown (map frontiers) or unseen and not occupied (coverage frontiers).
// neighbour(k, state, seen) gives neighbour k's state and seen flag, false when off the map.
template <typename Neighbour>
bool FrontierRule(CellState state, bool seen, bool map_source, Neighbour&& neighbour) {
  if (state != CellState::kFree || (!map_source && !seen)) return false;
  for (int k = 0; k < 4; ++k) {
    CellState s;
    bool s_seen;
    if (!neighbour(k, s, s_seen)) continue;
    if (map_source ? s == CellState::kUnknown : (!s_seen && s != CellState::kOccupied)) return true;
  }
  return false;
}

bool IsFrontierCell(const RobotMap& map, int x, int y, bool map_source) {
  const sim::GridSpec& g = map.grid();
  constexpr int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
  return FrontierRule(map.State(x, y), map.Seen(x, y), map_source, [&](int k, CellState& s, bool& seen) {
    const int nx = x + kDx[k], ny = y + kDy[k];
    if (!g.Contains(nx, ny)) return false;
    s = map.State(nx, ny);
    seen = map.Seen(nx, ny);
    return true;
  });
}

// IsFrontierCell for every cell of the rectangle [x0, x1] x [y0, y1] (on the map), into
// out[(y - y0) * (x1 - x0 + 1) + (x - x0)], from the map's rows read once with a cell's margin
// around the rectangle: the same tests on the same cells.
void MarkFrontierCells(const RobotMap& map, int x0, int x1, int y0, int y1, bool map_source, std::uint8_t* out) {
  const sim::GridSpec& g = map.grid();
  const int w = x1 - x0 + 3, h = y1 - y0 + 3;  // with the margin
  thread_local std::vector<CellState> st;
  thread_local std::vector<std::uint8_t> seen, inside;
  st.assign(static_cast<std::size_t>(w) * h, CellState::kUnknown);
  seen.assign(st.size(), 0);
  inside.assign(st.size(), 0);
  const int rx0 = std::max(0, x0 - 1), rx1 = std::min(g.nx - 1, x1 + 1);
  for (int y = std::max(0, y0 - 1); y <= std::min(g.ny - 1, y1 + 1); ++y) {
    const std::size_t row = static_cast<std::size_t>(y - y0 + 1) * w + (rx0 - x0 + 1);
    map.StateRow(rx0, rx1, y, st.data() + row);
    map.SeenRow(rx0, rx1, y, seen.data() + row);
    std::fill_n(inside.data() + row, rx1 - rx0 + 1, 1);
  }
  const std::ptrdiff_t step[4] = {1, -1, w, -w};  // IsFrontierCell's neighbour order
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y - y0 + 1) * w + (x - x0 + 1);
      out[static_cast<std::size_t>(y - y0) * (x1 - x0 + 1) + (x - x0)] =
          FrontierRule(st[c], seen[c] != 0, map_source, [&](int k, CellState& s, bool& s_seen) {
            const std::size_t n = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) + step[k]);
            if (!inside[n]) return false;
            s = st[n];
            s_seen = seen[n] != 0;
            return true;
          });
    }
}

// In view: the straight line between the centres of cells a and b crosses no occupied cell,
// the cells crossed being a + round((b - a) k / n) for k = 1..n-1, n = max(|bx - ax|, |by - ay|).
// Those offsets, for every b within r cells of a, are worked out once per r and thread.
struct ViewLines {
  std::vector<std::int32_t> first;         // per (dx + r) + (dy + r) (2r + 1): its offsets' start
  std::vector<std::pair<int, int>> cells;  // offsets from a, line after line
};

const ViewLines& LinesWithin(int r) {
  thread_local std::map<int, ViewLines> tables;
  auto [it, fresh] = tables.try_emplace(r);
  ViewLines& v = it->second;
  if (fresh) {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        v.first.push_back(static_cast<std::int32_t>(v.cells.size()));
        const int n = std::max(std::abs(dx), std::abs(dy));
        for (int k = 1; k < n; ++k)
          v.cells.emplace_back(static_cast<int>(std::lround(static_cast<double>(dx) * k / n)),
                               static_cast<int>(std::lround(static_cast<double>(dy) * k / n)));
      }
    v.first.push_back(static_cast<std::int32_t>(v.cells.size()));
  }
  return v;
}

}  // namespace

// Uncovered, unoccupied area within the radius of p and in view of it: what the robot could
// cover from there. Without the view test, the unknown inside and behind walls would count.
double ViewGain(const RobotMap& map, sim::Vec2 p, double radius_m, bool unknown_only) {
  const sim::GridSpec& g = map.grid();
  const int r = static_cast<int>(std::ceil(radius_m / g.resolution_m));
  const int cx = g.CellX(p.x), cy = g.CellY(p.y);
  const ViewLines& lines = LinesWithin(r);
  // The (2r + 1)^2 cells around the centre read once, row by row (cells off the map are
  // unknown and unseen, as State and Seen have them); every test below reads this copy.
  const int w = 2 * r + 1;
  thread_local std::vector<CellState> state;
  thread_local std::vector<std::uint8_t> seen;
  state.assign(static_cast<std::size_t>(w) * w, CellState::kUnknown);
  if (!unknown_only) seen.assign(static_cast<std::size_t>(w) * w, 0);
  const int x0 = std::max(0, cx - r), x1 = std::min(g.nx - 1, cx + r);
  for (int y = std::max(0, cy - r); y <= std::min(g.ny - 1, cy + r) && x0 <= x1; ++y) {
    const std::size_t row = static_cast<std::size_t>(y - cy + r) * w + (x0 - cx + r);
    map.StateRow(x0, x1, y, state.data() + row);
    if (!unknown_only) map.SeenRow(x0, x1, y, seen.data() + row);
  }
  auto at = [&](int ox, int oy) { return static_cast<std::size_t>(oy + r) * w + (ox + r); };
  int unknown = 0;
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x) {
      if (!g.Contains(x, y)) continue;
      const sim::Vec2 c = g.Center(x, y);
      const CellState st = state[at(x - cx, y - cy)];
      if (sim::Norm(c - p) > radius_m || st == CellState::kOccupied) continue;
      if (unknown_only ? st != CellState::kUnknown : seen[at(x - cx, y - cy)] != 0) continue;
      // In view: no occupied cell on the line between the centres.
      const std::size_t line = static_cast<std::size_t>(y - cy + r) * (2 * r + 1) + (x - cx + r);
      bool visible = true;
      for (std::int32_t k = lines.first[line]; k < lines.first[line + 1]; ++k) {
        const auto [ox, oy] = lines.cells[static_cast<std::size_t>(k)];
        if (state[at(ox, oy)] == CellState::kOccupied) {
          visible = false;
          break;
        }
      }
      if (visible) ++unknown;
    }
  return unknown * g.CellArea();
}

std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params) {
  const sim::GridSpec& g = map.grid();
  return ExtractFrontiers(map, params, g.origin, g.origin + sim::Vec2{g.nx * g.resolution_m, g.ny * g.resolution_m});
}

namespace {

// Clusters the frontier cells marked 1 in `mark` (the window of wx x wy cells from (x0, y0)),
// marking them 2 as it goes, and makes each cluster of at least min_cells a frontier with the
// gain `gain(goal)`. The one clustering of ExtractFrontiers and FrontierCache.
template <typename Gain>
std::vector<Frontier> Cluster(const sim::GridSpec& g, const FrontierParams& params, std::vector<std::uint8_t>& mark, int x0,
                              int y0, int wx, int wy, Gain&& gain) {
  std::vector<Frontier> out;
  const int max_extent_cells = std::max(1, static_cast<int>(params.max_extent_m / g.resolution_m));
  thread_local std::vector<std::pair<int, int>> cluster, stack;
  const std::size_t n = static_cast<std::size_t>(wx) * wy;
  for (std::size_t at = 0; at < n; ++at) {
    // Most of the map holds no frontier cell: skip eight cells at a time where none is marked.
    while (at + 8 <= n) {
      std::uint64_t word;
      std::memcpy(&word, &mark[at], sizeof word);
      if (word != 0) break;
      at += 8;
    }
    if (at >= n) break;
    if (mark[at] != 1) continue;
    const int sx = static_cast<int>(at % static_cast<std::size_t>(wx)), sy = static_cast<int>(at / static_cast<std::size_t>(wx));
    {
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
      int goal_x = 0, goal_y = 0;
      for (const auto& [x, y] : cluster) {
        const sim::Vec2 c = g.Center(x + x0, y + y0);
        const double d = sim::Norm(c - f.centroid);
        if (d < best) {
          best = d;
          f.goal = c;
          goal_x = x + x0;
          goal_y = y + y0;
        }
      }
      f.unknown_m2 = gain(f.goal, goal_x, goal_y);
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace

std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params, sim::Vec2 lo, sim::Vec2 hi) {
  const sim::GridSpec& g = map.grid();
  const int x0 = std::max(0, g.CellX(lo.x)), x1 = std::min(g.nx - 1, g.CellX(hi.x));
  const int y0 = std::max(0, g.CellY(lo.y)), y1 = std::min(g.ny - 1, g.CellY(hi.y));
  const int wx = x1 - x0 + 1, wy = y1 - y0 + 1;
  if (wx <= 0 || wy <= 0) return {};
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
  return Cluster(g, params, mark, x0, y0, wx, wy,
                 [&](sim::Vec2 goal, int, int) { return ViewGain(map, goal, params.gain_radius_m, map_source); });
}

std::vector<Frontier> FrontierCache::Extract(const RobotMap& map, const FrontierParams& params) {
  const bool map_source = params.source == "map";
  std::shared_ptr<Memory>& slot = map_source ? map_ : coverage_;
  if (!slot) slot = std::make_shared<Memory>();
  else if (slot.use_count() > 1) slot = std::make_shared<Memory>(*slot);  // shared with a copy: ours from now on
  Memory& m = *slot;
  const sim::GridSpec& g = map.grid();
  const MapParams& mp = map.params();
  const int rx = map.regions_x(), ry = map.regions_y();
  if (!(m.grid.origin == g.origin) || m.grid.resolution_m != g.resolution_m || m.grid.nx != g.nx || m.grid.ny != g.ny ||
      m.occupied_logodds != mp.occupied_logodds || m.free_logodds != mp.free_logodds ||
      m.stamps.size() != static_cast<std::size_t>(rx) * ry) {
    // Another map: start afresh, with every region changed.
    m.grid = g;
    m.occupied_logodds = mp.occupied_logodds;
    m.free_logodds = mp.free_logodds;
    m.marks = sim::TiledGrid<std::uint8_t, 4>(g.nx, g.ny, 0);
    m.stamps.assign(static_cast<std::size_t>(rx) * ry, kNoStamp);
    m.gains.clear();
  }
  // The regions changed since the last extraction; in each, and one cell around it (a cell's
  // mark depends on its 4-neighbours), the marks are made again.
  constexpr int R = RobotMap::kRegion;
  std::vector<std::uint8_t> dirty(m.stamps.size(), 0);
  for (int y = 0; y < ry; ++y)
    for (int x = 0; x < rx; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * rx + x;
      const std::uint64_t stamp = map.RegionStamp(x, y);
      if (stamp == m.stamps[i]) continue;
      m.stamps[i] = stamp;
      dirty[i] = 1;
      const int cx0 = std::max(0, x * R - 1), cx1 = std::min(g.nx - 1, x * R + R);
      const int cy0 = std::max(0, y * R - 1), cy1 = std::min(g.ny - 1, y * R + R);
      if (cx0 > cx1 || cy0 > cy1) continue;
      thread_local std::vector<std::uint8_t> fresh;
      fresh.resize(static_cast<std::size_t>(cx1 - cx0 + 1) * (cy1 - cy0 + 1));
      MarkFrontierCells(map, cx0, cx1, cy0, cy1, map_source, fresh.data());
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx) {
          const std::uint8_t mark = fresh[static_cast<std::size_t>(cy - cy0) * (cx1 - cx0 + 1) + (cx - cx0)];
          if (m.marks.Get(cx, cy) != mark) m.marks.Mutable(cx, cy) = mark;  // untouched tiles stay shared
        }
    }
  thread_local std::vector<std::uint8_t> work;
  work.resize(g.size());
  for (int y = 0; y < g.ny; ++y) m.marks.CopyRow(0, g.nx - 1, y, work.data() + static_cast<std::size_t>(y) * g.nx);
  // A gain depends only on the cells within its radius (the view lines run inside it): one from
  // the last extraction at the same goal is still exact when no region there has changed.
  const int r = static_cast<int>(std::ceil(params.gain_radius_m / g.resolution_m));
  if (m.gain_radius_m != params.gain_radius_m) m.gains.clear();
  m.gain_radius_m = params.gain_radius_m;
  std::vector<std::pair<std::size_t, double>> gains;
  auto gain = [&](sim::Vec2 goal, int gx, int gy) {
    const std::size_t cell = g.Index(gx, gy);
    bool clean = true;
    const int bx0 = std::max(0, (gx - r) / R), bx1 = std::min(rx - 1, std::max(0, gx + r) / R);
    const int by0 = std::max(0, (gy - r) / R), by1 = std::min(ry - 1, std::max(0, gy + r) / R);
    for (int by = by0; by <= by1 && clean; ++by)
      for (int bx = bx0; bx <= bx1 && clean; ++bx) clean = !dirty[static_cast<std::size_t>(by) * rx + bx];
    double value = -1.0;
    if (clean)
      for (const auto& [c, v] : m.gains)
        if (c == cell) {
          value = v;
          break;
        }
    if (value < 0.0) value = ViewGain(map, goal, params.gain_radius_m, map_source);
    gains.emplace_back(cell, value);
    return value;
  };
  std::vector<Frontier> out = Cluster(g, params, work, 0, 0, g.nx, g.ny, gain);
  m.gains = std::move(gains);
  return out;
}

std::size_t FrontierCache::OwnBytes(long holders) const {
  std::size_t b = 0;
  for (const auto* slot : {&coverage_, &map_}) {
    if (!*slot || slot->use_count() != holders) continue;
    const Memory& m = **slot;
    b += sizeof(Memory) + m.stamps.capacity() * sizeof(std::uint64_t) + m.gains.capacity() * sizeof(m.gains[0]) + m.marks.OwnBytes(1);  // the tiles only this memory holds
  }
  return b;
}

}  // namespace mldm::planner
