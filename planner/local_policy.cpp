#include "planner/local_policy.h"

#include <algorithm>
#include <bitset>
#include <cmath>

namespace mldm::planner {

LocalIrm::LocalIrm(const RobotMap& map, const CostGrid& costs, sim::Vec2 center, const LocalIrmParams& p) {
  const double half = p.size_m / 2;
  grid_.resolution_m = p.cell_m;
  grid_.origin = {std::floor((center.x - half) / p.cell_m) * p.cell_m, std::floor((center.y - half) / p.cell_m) * p.cell_m};
  grid_.nx = grid_.ny = static_cast<int>(std::ceil(p.size_m / p.cell_m));
  cells_.assign(grid_.size(), {});
  const sim::GridSpec& mg = map.grid();
  const int per = std::max(1, static_cast<int>(std::lround(p.cell_m / mg.resolution_m)));
  // The cost grid is a window of the map at the map's resolution, so a map cell's risk is read
  // by index (its centre lies in the window cell offset by the window's origin), which is what
  // RiskAt finds from the centre; when the grids are not so aligned, RiskAt it is.
  const sim::GridSpec& cg = costs.grid();
  const int ox = static_cast<int>(std::lround((cg.origin.x - mg.origin.x) / mg.resolution_m));
  const int oy = static_cast<int>(std::lround((cg.origin.y - mg.origin.y) / mg.resolution_m));
  const bool aligned = cg.resolution_m == mg.resolution_m && cg.nx > 0 && cg.ny > 0 &&
                       cg.CellX(mg.Center(ox, 0).x) == 0 && cg.CellX(mg.Center(ox + cg.nx - 1, 0).x) == cg.nx - 1 &&
                       cg.CellY(mg.Center(0, oy).y) == 0 && cg.CellY(mg.Center(0, oy + cg.ny - 1).y) == cg.ny - 1;
  auto risk_of = [&](int mx, int my) {
    if (!aligned) return costs.RiskAt(mg.Center(mx, my));
    const int x = mx - ox, y = my - oy;
    return cg.Contains(x, y) ? costs.Risk(x, y) : 0.0f;
  };
  // The first map column and row of each local column and row, and the map rows read a row at
  // a time (states and seen flags) over the columns the local grid spans. The counts and the
  // maximum below do not depend on the order the map cells come in.
  std::vector<int> mx0(static_cast<std::size_t>(grid_.nx)), my0(static_cast<std::size_t>(grid_.ny));
  for (int x = 0; x < grid_.nx; ++x) mx0[static_cast<std::size_t>(x)] = mg.CellX(grid_.origin.x + x * p.cell_m + 1e-9);
  for (int y = 0; y < grid_.ny; ++y) my0[static_cast<std::size_t>(y)] = mg.CellY(grid_.origin.y + y * p.cell_m + 1e-9);
  const int lo_x = grid_.nx > 0 ? std::max(0, mx0.front()) : 0;
  const int hi_x = grid_.nx > 0 ? std::min(mg.nx - 1, mx0.back() + per - 1) : -1;
  thread_local std::vector<CellState> states;
  thread_local std::vector<std::uint8_t> seen;
  states.resize(static_cast<std::size_t>(std::max(0, hi_x - lo_x + 1)));
  seen.resize(states.size());
  struct Tally {
    int free_unseen = 0, unknown = 0, known_free = 0;
    float risk = 0.0f;
    bool opaque = false;
  };
  std::vector<Tally> tally(static_cast<std::size_t>(grid_.nx));
  for (int y = 0; y < grid_.ny; ++y) {
    std::fill(tally.begin(), tally.end(), Tally{});
    for (int dy = 0; dy < per; ++dy) {
      const int my = my0[static_cast<std::size_t>(y)] + dy;
      if (my < 0 || my >= mg.ny || lo_x > hi_x) continue;
      map.StateRow(lo_x, hi_x, my, states.data());
      map.SeenRow(lo_x, hi_x, my, seen.data());
      for (int x = 0; x < grid_.nx; ++x) {
        Tally& t = tally[static_cast<std::size_t>(x)];
        for (int dx = 0; dx < per; ++dx) {
          const int mx = mx0[static_cast<std::size_t>(x)] + dx;
          if (mx < 0 || mx >= mg.nx) continue;
          const CellState st = states[static_cast<std::size_t>(mx - lo_x)];
          if (st == CellState::kOccupied) t.opaque = true;
          else if (!seen[static_cast<std::size_t>(mx - lo_x)]) (st == CellState::kFree ? t.free_unseen : t.unknown)++;
          t.known_free += st == CellState::kFree;
          t.risk = std::max(t.risk, risk_of(mx, my));
        }
      }
    }
    for (int x = 0; x < grid_.nx; ++x) {
      LocalCell& cell = cells_[grid_.Index(x, y)];
      const Tally& t = tally[static_cast<std::size_t>(x)];
      cell.traversable = !costs.BlockedAt(grid_.Center(x, y));
      cell.opaque = t.opaque;
      // Unknown space counts as coverable only in cells clear of walls that the map also knows
      // free space in (the edge of the known): the unknown inside or behind a wall can never be
      // seen, and the LiDAR maps open space far beyond the coverage radius anyway.
      const int uncovered = t.free_unseen + (t.opaque || t.known_free == 0 ? 0 : t.unknown);
      cell.uncovered_m2 = static_cast<float>(uncovered * mg.CellArea());
      cell.risk = t.risk;
    }
  }
}

double LocalIrm::TotalUncoveredM2() const {
  double s = 0.0;
  for (const auto& c : cells_) s += c.uncovered_m2;
  return s;
}

namespace {

constexpr int kMaxCells = 32 * 32;  // local IRMs up to 32 x 32 cells
using CellSet = std::bitset<kMaxCells>;

// The cells within the view radius of a node, each with the cells its line of sight crosses
// (a Bresenham line from the node, ends excluded): the reward counts only what is in view.
struct ViewCell {
  int dx, dy;
  std::vector<std::pair<int, int>> between;
};

std::vector<ViewCell> ViewStencil(double radius_m, double cell_m) {
  const int r = static_cast<int>(std::ceil(radius_m / cell_m));
  std::vector<ViewCell> out;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if ((dx * dx + dy * dy) * cell_m * cell_m > radius_m * radius_m) continue;
      ViewCell v{dx, dy, {}};
      const int n = std::max(std::abs(dx), std::abs(dy));
      for (int k = 1; k < n; ++k) {
        const int x = static_cast<int>(std::lround(static_cast<double>(dx) * k / n));
        const int y = static_cast<int>(std::lround(static_cast<double>(dy) * k / n));
        if (v.between.empty() || v.between.back() != std::make_pair(x, y)) v.between.emplace_back(x, y);
      }
      out.push_back(std::move(v));
    }
  return out;
}

// The cells in view of each local cell (and their uncovered area), in stencil order, worked out
// once per search: the beam search asks the same cells many times over. Kept in one pool, each
// cell's list contiguous.
class ViewMemo {
 public:
  struct List {
    const std::pair<int, float>* begin_;
    const std::pair<int, float>* end_;
    const std::pair<int, float>* begin() const { return begin_; }
    const std::pair<int, float>* end() const { return end_; }
  };
  ViewMemo(const LocalIrm& irm, const std::vector<ViewCell>& stencil)
      : irm_(irm), stencil_(stencil), first_(irm.grid().size(), -1), count_(irm.grid().size(), 0) {
    pool_.reserve(irm.grid().size() * 8);
  }
  List At(int x, int y) {
    const sim::GridSpec& g = irm_.grid();
    const std::size_t at = g.Index(x, y);
    if (first_[at] < 0) {
      first_[at] = static_cast<std::int32_t>(pool_.size());
      for (const ViewCell& v : stencil_) {
        const int cx = x + v.dx, cy = y + v.dy;
        if (!g.Contains(cx, cy)) continue;
        // A cell with nothing left to cover adds exactly 0 to every sum of this memo, and whether
        // it is marked collected matters to nothing but such sums: it is left out of the list.
        if (irm_.At(cx, cy).uncovered_m2 == 0.0f) continue;
        bool visible = true;
        for (const auto& [bx, by] : v.between)
          if (g.Contains(x + bx, y + by) && irm_.At(x + bx, y + by).opaque) {
            visible = false;
            break;
          }
        if (visible) pool_.emplace_back(static_cast<int>(g.Index(cx, cy)), irm_.At(cx, cy).uncovered_m2);
      }
      count_[at] = static_cast<std::int32_t>(pool_.size()) - first_[at];
    }
    const std::pair<int, float>* b = pool_.data() + first_[at];
    return {b, b + count_[at]};
  }
  // The uncovered area in view of (x, y) not yet in `collected`, which it marks; Peek leaves
  // `collected` as it is (scoring a move before taking it).
  double Gain(int x, int y, CellSet& collected) {
    double sum = 0.0;
    for (const auto& [i, area] : At(x, y))
      if (!collected[static_cast<std::size_t>(i)]) {
        collected.set(static_cast<std::size_t>(i));
        sum += area;
      }
    return sum;
  }
  double Peek(int x, int y, const CellSet& collected) {
    double sum = 0.0;
    for (const auto& [i, area] : At(x, y))
      if (!collected[static_cast<std::size_t>(i)]) sum += area;
    return sum;
  }

 private:
  const LocalIrm& irm_;
  const std::vector<ViewCell>& stencil_;
  std::vector<std::pair<int, float>> pool_;
  std::vector<std::int32_t> first_, count_;  // each cell's list in the pool (-1: not yet worked out)
};

// A beam's path is a chain of nodes (shared by the beams that extend it), so keeping a beam
// copies no path.
struct PathNode {
  int cell, parent;  // parent -1: the start
};

struct Beam {
  int node = 0;            // the path's last node
  CellSet collected;       // cells whose uncovered area this path has already counted
  CellSet visited;
  double value = 0.0;      // discounted reward so far
  double risk = 0.0;
};

}  // namespace

double PathUtility(const LocalIrm& irm, const std::vector<sim::Vec2>& path, const LocalPolicyParams& p) {
  const sim::GridSpec& g = irm.grid();
  if (static_cast<int>(g.size()) > kMaxCells || path.empty()) return 0.0;
  const auto stencil = ViewStencil(p.view_radius_m, g.resolution_m);
  ViewMemo memo(irm, stencil);
  CellSet collected;
  double value = 0.0, discount = 1.0;
  int last = -1, steps = 0;
  for (std::size_t i = 0; i < path.size() && steps <= p.horizon; ++i) {
    const int x = g.CellX(path[i].x), y = g.CellY(path[i].y);
    if (!g.Contains(x, y)) break;
    const int cell = static_cast<int>(g.Index(x, y));
    if (cell == last) continue;
    last = cell;
    const double gain = memo.Gain(x, y, collected);
    if (steps > 0) value += discount * gain;  // the first node is where the robot stands
    discount *= p.discount;
    ++steps;
  }
  return value;
}


LocalPolicy SolveLocalPolicy(const LocalIrm& irm, sim::Vec2 robot, const LocalPolicyParams& p) {
  const sim::GridSpec& g = irm.grid();
  LocalPolicy out;
  const int sx = g.CellX(robot.x), sy = g.CellY(robot.y);
  if (!g.Contains(sx, sy) || static_cast<int>(g.size()) > kMaxCells) return out;
  const auto stencil = ViewStencil(p.view_radius_m, g.resolution_m);
  std::vector<PathNode> nodes{{static_cast<int>(g.Index(sx, sy)), -1}};
  Beam start;
  start.visited.set(static_cast<std::size_t>(nodes[0].cell));
  // What the robot sees from where it stands is not the policy's doing: count it as collected.
  ViewMemo memo(irm, stencil);
  memo.Gain(sx, sy, start.collected);
  std::vector<Beam> beams{start}, next;
  constexpr int kDx[8] = {1, 0, -1, 0, 1, -1, -1, 1}, kDy[8] = {0, 1, 0, -1, 1, 1, -1, -1};
  // Score every extension without copying its beam, keep the best, and only then build the
  // kept beams. The best are those of a stable sort by value, best first (the fixed action
  // order among equal values): a partial sort by (value, position in the list) gives the same.
  struct Move {
    double value, risk;
    int parent, cell;  // cell -1: the parent ends here (a dead end)
    int order;         // position in the list of moves
  };
  std::vector<Move> moves;
  moves.reserve(static_cast<std::size_t>(p.beam_width) * 8 + 8);
  double discount = 1.0;
  for (int t = 1; t <= p.horizon; ++t) {
    discount *= p.discount;
    moves.clear();
    for (std::size_t bi = 0; bi < beams.size(); ++bi) {
      const Beam& b = beams[bi];
      const int cur = nodes[static_cast<std::size_t>(b.node)].cell;
      const int x = cur % g.nx, y = cur / g.nx;
      bool extended = false;
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kDx[k], ny = y + kDy[k];
        if (!g.Contains(nx, ny) || !irm.At(nx, ny).traversable) continue;
        if (k >= 4 && (!irm.At(nx, y).traversable || !irm.At(x, ny).traversable)) continue;
        const auto ni = static_cast<int>(g.Index(nx, ny));
        if (b.visited[ni]) continue;
        const double len = g.resolution_m * (k >= 4 ? std::sqrt(2.0) : 1.0);
        moves.push_back({b.value + discount * memo.Peek(nx, ny, b.collected),
                         b.risk + 0.5 * (irm.At(x, y).risk + irm.At(nx, ny).risk) * len, static_cast<int>(bi), ni,
                         static_cast<int>(moves.size())});
        extended = true;
      }
      if (!extended) moves.push_back({b.value, b.risk, static_cast<int>(bi), -1, static_cast<int>(moves.size())});
    }
    const auto better = [](const Move& a, const Move& b) { return a.value != b.value ? a.value > b.value : a.order < b.order; };
    const std::size_t keep = std::min(moves.size(), static_cast<std::size_t>(std::max(p.beam_width, 0)));
    std::partial_sort(moves.begin(), moves.begin() + static_cast<std::ptrdiff_t>(keep), moves.end(), better);
    moves.resize(keep);
    next.clear();
    for (const Move& m : moves) {
      next.push_back(beams[static_cast<std::size_t>(m.parent)]);
      Beam& c = next.back();
      if (m.cell >= 0) {
        nodes.push_back({m.cell, c.node});
        c.node = static_cast<int>(nodes.size()) - 1;
        c.visited.set(static_cast<std::size_t>(m.cell));
        memo.Gain(m.cell % g.nx, m.cell / g.nx, c.collected);
      }
      c.value = m.value;
      c.risk = m.risk;
    }
    std::swap(beams, next);
  }
  const Beam& best = beams.front();
  std::vector<int> cells;
  for (int n = best.node; n >= 0; n = nodes[static_cast<std::size_t>(n)].parent) cells.push_back(nodes[static_cast<std::size_t>(n)].cell);
  std::reverse(cells.begin(), cells.end());
  out.utility = best.value;
  out.risk = best.risk;
  out.found = best.value >= p.min_reward_m2 && cells.size() > 1;
  for (int c : cells) out.path.push_back(g.Center(c % g.nx, c / g.nx));
  // The goal: the first node by which most of the reward is collected and that is not at the
  // robot's feet; a path that loops back would otherwise end where it began.
  out.goal_index = out.path.size() - 1;
  {
    CellSet collected;
    memo.Gain(sx, sy, collected);
    double value = 0.0, weight = 1.0;
    for (std::size_t i = 1; i < cells.size(); ++i) {
      weight *= p.discount;
      const int c = cells[i];
      value += weight * memo.Gain(c % g.nx, c / g.nx, collected);
      if (value >= p.goal_share * best.value && sim::Norm(out.path[i] - robot) >= p.min_goal_distance_m) {
        out.goal_index = i;
        break;
      }
    }
  }
  return out;
}

}  // namespace mldm::planner
