#include "planner/astar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

#include "sim/terrain.h"

namespace mldm::planner {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

CostGrid::CostGrid(const RobotMap& map, const sim::TerrainBelief& terrain, const sim::TerrainSensorParams& sensor,
                   const CostParams& p, sim::Vec2 lo, sim::Vec2 hi, double clearance_read_m) {
  const sim::GridSpec& mg = map.grid();
  const int x0 = std::max(0, mg.CellX(lo.x)), x1 = std::min(mg.nx - 1, mg.CellX(hi.x));
  const int y0 = std::max(0, mg.CellY(lo.y)), y1 = std::min(mg.ny - 1, mg.CellY(hi.y));
  grid_.resolution_m = mg.resolution_m;
  grid_.origin = {mg.origin.x + x0 * mg.resolution_m, mg.origin.y + y0 * mg.resolution_m};
  grid_.nx = std::max(0, x1 - x0 + 1);
  grid_.ny = std::max(0, y1 - y0 + 1);
  const std::size_t n = grid_.size();
  std::vector<std::uint8_t> occupied(n, 0);
  std::vector<CellState> state(n);
  if (grid_.nx > 0)
    for (int y = 0; y < grid_.ny; ++y) map.StateRow(x0, x1, y0 + y, state.data() + grid_.Index(0, y));
  for (std::size_t i = 0; i < n; ++i) occupied[i] = state[i] == CellState::kOccupied;
  // The bound in cells: one more than the reads need, so that float rounding of bound x
  // resolution cannot bring a bounded value below what is read; never below the hard and soft
  // clearances the costs below compare with.
  const double read = std::max({clearance_read_m, p.hard_clearance_m, p.soft_clearance_m});
  const int bound = clearance_read_m > 0.0 && std::isfinite(read) && read / mg.resolution_m < 1e6
                        ? static_cast<int>(std::ceil(read / mg.resolution_m)) + 1
                        : 0;
  clearance_m_ = sim::DistanceTransform(occupied, grid_.nx, grid_.ny, bound);
  for (float& d : clearance_m_) d *= static_cast<float>(grid_.resolution_m);
  cost_.assign(n, kInf);
  risk_.assign(n, 0.0f);
  const sim::GridSpec& tg = terrain.grid();
  const bool cached = sensor == terrain.params();  // the belief keeps each cell's risk under its own parameters
  // The terrain cell of a window cell's centre: its column depends on x alone, its row on y alone.
  thread_local std::vector<int> terrain_x, terrain_y;
  terrain_x.resize(static_cast<std::size_t>(grid_.nx));
  terrain_y.resize(static_cast<std::size_t>(grid_.ny));
  for (int x = 0; x < grid_.nx; ++x) terrain_x[static_cast<std::size_t>(x)] = tg.CellX(grid_.Center(x, 0).x);
  for (int y = 0; y < grid_.ny; ++y) terrain_y[static_cast<std::size_t>(y)] = tg.CellY(grid_.Center(0, y).y);
  // Each window row's terrain cells read at once: its columns map to a run of terrain columns
  // (terrain_x does not decrease along x), copied from the belief's tiles in one go.
  thread_local std::vector<sim::FeatureBelief> terrain_row;
  const int tx_lo = grid_.nx > 0 ? std::max(0, terrain_x.front()) : 0;
  const int tx_hi = grid_.nx > 0 ? std::min(tg.nx - 1, terrain_x.back()) : -1;
  terrain_row.resize(static_cast<std::size_t>(std::max(0, tx_hi - tx_lo + 1)));
  for (int y = 0; y < grid_.ny; ++y) {
    const int ty = terrain_y[static_cast<std::size_t>(y)];
    const bool row_in = ty >= 0 && ty < tg.ny && tx_lo <= tx_hi;
    if (row_in) terrain.cells().CopyRow(tx_lo, tx_hi, ty, terrain_row.data());
    for (int x = 0; x < grid_.nx; ++x) {
      const std::size_t i = grid_.Index(x, y);
      const int tx = terrain_x[static_cast<std::size_t>(x)];
      double risk = p.unobserved_risk;
      if (row_in && tg.Contains(tx, ty)) {
        const sim::FeatureBelief& b = terrain_row[static_cast<std::size_t>(tx - tx_lo)];
        if (b.weight > 0.0f) risk = cached ? b.risk : terrain.PerceivedRisk(tx, ty, sensor);  // observed
      }
      risk_[i] = static_cast<float>(risk);
      if (state[i] == CellState::kOccupied) continue;
      if (state[i] == CellState::kUnknown && !p.unknown_passable) continue;
      const double d = clearance_m_[i];
      if (d < p.hard_clearance_m || risk > p.max_risk) continue;
      double mult = 1.0 + p.risk_weight * risk;
      if (d < p.soft_clearance_m)
        mult += p.clearance_weight * (p.soft_clearance_m - d) / (p.soft_clearance_m - p.hard_clearance_m);
      if (state[i] == CellState::kUnknown) mult *= p.unknown_cost;
      cost_[i] = static_cast<float>(mult);
    }
  }
  MakeSearchTables();
}

namespace {
// The searches' 8 directions, in the order they take them.
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
}  // namespace

void CostGrid::MakeSearchTables() {
  const int nx = grid_.nx, ny = grid_.ny, pw = nx + 2;
  if (nx <= 0 || ny <= 0) {
    padded_.clear();
    moves_.clear();
    return;
  }
  const std::size_t size = static_cast<std::size_t>(pw) * (ny + 2);
  padded_.assign(size, kInf);
  for (int y = 0; y < ny; ++y)
    std::copy_n(cost_.data() + grid_.Index(0, y), nx, padded_.data() + static_cast<std::size_t>(y + 1) * pw + 1);
  // Row by row (the compiler vectorizes it): the bits follow kDx / kDy.
  std::vector<std::uint8_t> open(size);
  for (std::size_t i = 0; i < size; ++i) open[i] = std::isfinite(padded_[i]) ? 1 : 0;
  moves_.assign(size, 0);
  for (int y = 1; y <= ny; ++y) {
    const std::uint8_t* c = open.data() + static_cast<std::size_t>(y) * pw;
    const std::uint8_t* up = c + pw;
    const std::uint8_t* down = c - pw;
    std::uint8_t* m = moves_.data() + static_cast<std::size_t>(y) * pw;
    for (int x = 1; x <= nx; ++x) {
      const std::uint8_t e = c[x + 1], w = c[x - 1], n = up[x], s = down[x];
      m[x] = static_cast<std::uint8_t>(e | (w << 1) | (n << 2) | (s << 3) | ((up[x + 1] & e & n) << 4) |
                                       ((down[x + 1] & e & s) << 5) | ((up[x - 1] & w & n) << 6) |
                                       ((down[x - 1] & w & s) << 7));
    }
  }
}

float CostGrid::RiskAt(sim::Vec2 p) const {
  const int x = grid_.CellX(p.x), y = grid_.CellY(p.y);
  return grid_.Contains(x, y) ? risk_[grid_.Index(x, y)] : 0.0f;
}

float CostGrid::ClearanceAt(sim::Vec2 p) const {
  const int x = grid_.CellX(p.x), y = grid_.CellY(p.y);
  return grid_.Contains(x, y) ? clearance_m_[grid_.Index(x, y)] : 0.0f;
}

void CostGrid::Block(const std::vector<std::pair<sim::Vec2, double>>& places, double radius_m) {
  if (places.empty()) return;
  const int r = static_cast<int>(std::ceil(radius_m / grid_.resolution_m));
  for (const auto& [p, until] : places) {
    const int cx = grid_.CellX(p.x), cy = grid_.CellY(p.y);
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x)
        if (grid_.Contains(x, y) && sim::Norm(grid_.Center(x, y) - p) <= radius_m) cost_[grid_.Index(x, y)] = kInf;
  }
  MakeSearchTables();
}

double PathRisk(const CostGrid& costs, const std::vector<sim::Vec2>& path) {
  double j = 0.0;
  const double step = costs.grid().resolution_m / 2;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const sim::Vec2 a = path[i - 1], b = path[i];
    const double len = sim::Norm(b - a);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 0; k < n; ++k) j += costs.RiskAt(a + (b - a) * ((k + 0.5) / n)) * (len / n);
  }
  return j;
}

GridDistances Dijkstra(const CostGrid& costs, sim::Vec2 start) {
  const sim::GridSpec& g = costs.grid();
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  GridDistances out{std::vector<double>(g.size(), kInfD), std::vector<double>(g.size(), kInfD),
                    std::vector<std::int32_t>(g.size(), -1)};
  const int sx = g.CellX(start.x), sy = g.CellY(start.y);
  if (!g.Contains(sx, sy)) return out;
  // The padded costs and each cell's allowed moves (CostGrid::MakeSearchTables).
  const int nx = g.nx, pw = nx + 2;
  const std::vector<float>& padded = costs.padded_costs();
  const std::vector<std::uint8_t>& moves = costs.moves();
  // The open cells in a 4-ary min-heap by (cost, cell), each cell once, its key lowered as its
  // cost falls. A cell's cost only falls, so (cost, cell) keys are unique, and the cells come out
  // in the same order as from a heap of every (cost, cell) ever pushed with the stale ones
  // skipped; a cell's cost never falls again once out (the costs are not negative).
  struct Item {
    double key;
    std::int32_t cell;
  };
  thread_local std::vector<Item> heap;
  thread_local std::vector<std::int32_t> slot;  // each cell's place in the heap, -1 when not in it
  heap.clear();
  slot.assign(g.size(), -1);
  const auto less = [](const Item& a, const Item& b) { return a.key < b.key || (a.key == b.key && a.cell < b.cell); };
  const auto up = [&](std::size_t i) {
    const Item it = heap[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!less(it, heap[parent])) break;
      heap[i] = heap[parent];
      slot[static_cast<std::size_t>(heap[i].cell)] = static_cast<std::int32_t>(i);
      i = parent;
    }
    heap[i] = it;
    slot[static_cast<std::size_t>(it.cell)] = static_cast<std::int32_t>(i);
  };
  const auto pop = [&]() {
    const Item top = heap.front();
    slot[static_cast<std::size_t>(top.cell)] = -1;
    const Item last = heap.back();
    heap.pop_back();
    const std::size_t n = heap.size();
    if (n > 0) {
      std::size_t i = 0;
      while (true) {
        const std::size_t first = 4 * i + 1;
        if (first >= n) break;
        std::size_t best = first;
        const std::size_t end = std::min(first + 4, n);
        for (std::size_t j = first + 1; j < end; ++j)
          if (less(heap[j], heap[best])) best = j;
        if (!less(heap[best], last)) break;
        heap[i] = heap[best];
        slot[static_cast<std::size_t>(heap[i].cell)] = static_cast<std::int32_t>(i);
        i = best;
      }
      heap[i] = last;
      slot[static_cast<std::size_t>(last.cell)] = static_cast<std::int32_t>(i);
    }
    return top;
  };
  const auto s0 = static_cast<std::int32_t>(g.Index(sx, sy));
  out.cost[s0] = out.length[s0] = 0.0;
  heap.push_back({0.0, s0});
  slot[static_cast<std::size_t>(s0)] = 0;
  std::ptrdiff_t offset[8], cell_offset[8];
  for (int k = 0; k < 8; ++k) {
    offset[k] = kDx[k] + static_cast<std::ptrdiff_t>(kDy[k]) * pw;
    cell_offset[k] = kDx[k] + static_cast<std::ptrdiff_t>(kDy[k]) * nx;
  }
  const double res = g.resolution_m;
  const double step_of[2] = {res * 1.0, res * std::numbers::sqrt2};
  const double half_step_of[2] = {step_of[0] * 0.5, step_of[1] * 0.5};
  while (!heap.empty()) {
    const auto [d, cell] = pop();
    const int x = cell % nx, y = cell / nx;
    const std::ptrdiff_t p = static_cast<std::ptrdiff_t>(y + 1) * pw + (x + 1);
    const float here = padded[static_cast<std::size_t>(p)];
    const bool here_blocked = !std::isfinite(here);  // only the start may be
    const double length_here = out.length[cell];
    // The allowed moves in order of k, lowest bit first.
    for (unsigned bits = moves[static_cast<std::size_t>(p)]; bits != 0; bits &= bits - 1) {
      const int k = __builtin_ctz(bits);
      const std::ptrdiff_t q = p + offset[k];
      const bool diagonal = k >= 4;
      const float there = padded[static_cast<std::size_t>(q)];
      const double nd = d + half_step_of[diagonal] * (there + (here_blocked ? there : here));
      const auto n = static_cast<std::int32_t>(cell + cell_offset[k]);
      if (nd < out.cost[n]) {
        out.cost[n] = nd;
        out.length[n] = length_here + step_of[diagonal];
        out.parent[n] = cell;
        const std::int32_t at = slot[static_cast<std::size_t>(n)];
        if (at >= 0) {
          heap[static_cast<std::size_t>(at)].key = nd;
          up(static_cast<std::size_t>(at));
        } else {
          heap.push_back({nd, n});
          up(heap.size() - 1);
        }
      }
    }
  }
  return out;
}

bool GridDistances::Reachable(const sim::GridSpec& g, sim::Vec2 p) const {
  const int x = g.CellX(p.x), y = g.CellY(p.y);
  return g.Contains(x, y) && std::isfinite(cost[g.Index(x, y)]);
}

std::vector<sim::Vec2> GridPath(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double spacing_m) {
  if (!d.Reachable(g, p)) return {};
  const int every = std::max(1, static_cast<int>(std::lround(spacing_m / g.resolution_m)));
  std::vector<sim::Vec2> reversed;
  int k = 0;
  for (std::int32_t c = d.parent[g.Index(g.CellX(p.x), g.CellY(p.y))]; c >= 0 && d.parent[c] >= 0; c = d.parent[c])
    if (++k % every == 0) reversed.push_back(g.Center(c % g.nx, c / g.nx));
  return {reversed.rbegin(), reversed.rend()};
}

std::int64_t ReachableCellNear(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double tolerance_m) {
  const int cx = g.CellX(p.x), cy = g.CellY(p.y);
  if (g.Contains(cx, cy) && std::isfinite(d.cost[g.Index(cx, cy)])) return static_cast<std::int64_t>(g.Index(cx, cy));
  const int r = static_cast<int>(std::ceil(tolerance_m / g.resolution_m));
  std::int64_t best = -1;
  double best_d = tolerance_m;
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x) {
      if (!g.Contains(x, y) || !std::isfinite(d.cost[g.Index(x, y)])) continue;
      const double dist = sim::Norm(g.Center(x, y) - p);
      if (dist < best_d || (best < 0 && dist == best_d)) {  // scan order breaks ties: deterministic
        best_d = dist;
        best = static_cast<std::int64_t>(g.Index(x, y));
      }
    }
  return best;
}

std::optional<sim::Vec2> ReachableNear(const sim::GridSpec& g, const GridDistances& d, sim::Vec2 p, double tolerance_m) {
  if (d.Reachable(g, p)) return p;
  const std::int64_t c = ReachableCellNear(g, d, p, tolerance_m);
  if (c < 0) return std::nullopt;
  return g.Center(static_cast<int>(c % g.nx), static_cast<int>(c / g.nx));
}

std::optional<AstarResult> Astar(const CostGrid& costs, sim::Vec2 start, sim::Vec2 goal) {
  const sim::GridSpec& g = costs.grid();
  const int sx = g.CellX(start.x), sy = g.CellY(start.y), gx = g.CellX(goal.x), gy = g.CellY(goal.y);
  if (!g.Contains(sx, sy) || costs.Blocked(gx, gy)) return std::nullopt;
  const double res = g.resolution_m;
  const std::size_t n = g.size();
  thread_local std::vector<double> best;
  thread_local std::vector<std::int32_t> parent;
  thread_local std::vector<std::uint8_t> closed;
  best.assign(n, std::numeric_limits<double>::infinity());
  parent.assign(n, -1);
  closed.assign(n, 0);
  auto h = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    return res * (std::max(dx, dy) + (std::numbers::sqrt2 - 1.0) * std::min(dx, dy));
  };
  struct Entry {
    double f;
    double g;
    std::int32_t cell;
    // Ties broken by cell index so that the search order never depends on the heap's layout.
    bool operator>(const Entry& o) const { return f != o.f ? f > o.f : cell > o.cell; }
  };
  // The open list as std::priority_queue keeps it (push_back and push_heap, pop_heap and
  // pop_back, with the same comparison), in a vector kept between calls.
  thread_local std::vector<Entry> open;
  open.clear();
  const auto push = [&](const Entry& entry) {
    open.push_back(entry);
    std::push_heap(open.begin(), open.end(), std::greater<>());
  };
  const auto start_cell = static_cast<std::int32_t>(g.Index(sx, sy));
  const auto goal_cell = static_cast<std::int32_t>(g.Index(gx, gy));
  best[start_cell] = 0.0f;
  push({h(sx, sy), 0.0, start_cell});
  AstarResult result;
  // The padded costs and each cell's allowed moves (CostGrid::MakeSearchTables).
  const int pw = g.nx + 2;
  const std::vector<float>& padded = costs.padded_costs();
  const std::vector<std::uint8_t>& moves = costs.moves();
  const double step_of[2] = {res * 1.0, res * std::numbers::sqrt2};
  const double half_step_of[2] = {step_of[0] * 0.5, step_of[1] * 0.5};
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), std::greater<>());
    const Entry e = open.back();
    open.pop_back();
    if (closed[e.cell]) continue;
    closed[e.cell] = 1;
    ++result.expansions;
    if (e.cell == goal_cell) break;
    const int x = e.cell % g.nx, y = e.cell / g.nx;
    const std::size_t p = static_cast<std::size_t>(y + 1) * pw + (x + 1);
    const float here = padded[p];
    const bool here_blocked = !std::isfinite(here);  // only the start may be
    for (unsigned bits = moves[p]; bits != 0; bits &= bits - 1) {
      const int k = __builtin_ctz(bits);
      const int nx = x + kDx[k], ny = y + kDy[k];
      const auto cell = static_cast<std::int32_t>(g.Index(nx, ny));
      if (closed[cell]) continue;
      const bool diagonal = k >= 4;
      const float there = padded[static_cast<std::size_t>(ny + 1) * pw + (nx + 1)];
      const double ng = e.g + half_step_of[diagonal] * (there + (here_blocked ? there : here));
      if (ng < best[cell]) {
        best[cell] = ng;
        parent[cell] = e.cell;
        push({ng + h(nx, ny), ng, cell});
      }
    }
  }
  if (!closed[goal_cell]) return std::nullopt;
  result.cost = best[goal_cell];
  std::vector<sim::Vec2> reversed{goal};
  for (std::int32_t c = parent[goal_cell]; c >= 0 && c != start_cell; c = parent[c])
    reversed.push_back(g.Center(c % g.nx, c / g.nx));
  reversed.push_back(start);
  result.path.assign(reversed.rbegin(), reversed.rend());
  return result;
}

}  // namespace mldm::planner
