#include "planner/robot_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <numbers>

#include "sim/fast_math.h"
#include "sim/input.h"
#include "sim/world.h"

namespace mldm::planner {

namespace {
// The grid, once its size is known to be within the limit of grid cells (sim/input.h).
sim::GridSpec CheckedGrid(sim::Vec2 lo, sim::Vec2 hi, double resolution_m) {
  sim::RequireGridCells(hi.x - lo.x, hi.y - lo.y, resolution_m, "configuration", "planner.map.resolution_m", "robot map");
  return sim::GridSpec::Covering(lo, hi, resolution_m);
}
}  // namespace

RobotMap::RobotMap(sim::Vec2 lo, sim::Vec2 hi, const MapParams& params)
    : grid_(CheckedGrid(lo, hi, params.resolution_m)),
      params_(params),
      logodds_(grid_.nx, grid_.ny, 0),
      seen_(grid_.nx, grid_.ny, 0),
      regions_x_((grid_.nx + kRegion - 1) / kRegion),
      regions_y_((grid_.ny + kRegion - 1) / kRegion),
      region_stamp_(static_cast<std::size_t>(regions_x_) * regions_y_, 0) {}

std::uint64_t RobotMap::NextStamp() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

CellState RobotMap::State(int ix, int iy) const {
  if (!grid_.Contains(ix, iy)) return CellState::kUnknown;
  const int l = logodds_.Get(ix, iy);
  if (l > params_.occupied_logodds) return CellState::kOccupied;
  if (l < params_.free_logodds) return CellState::kFree;
  return CellState::kUnknown;
}

void RobotMap::StateRow(int x0, int x1, int iy, CellState* out) const {
  thread_local std::vector<std::int8_t> row;
  row.resize(static_cast<std::size_t>(std::max(0, x1 - x0 + 1)));
  if (row.empty()) return;
  logodds_.CopyRow(x0, x1, iy, row.data());
  for (const std::int8_t l : row)
    *out++ = l > params_.occupied_logodds ? CellState::kOccupied : l < params_.free_logodds ? CellState::kFree : CellState::kUnknown;
}

CellState RobotMap::StateAt(sim::Vec2 p) const { return State(grid_.CellX(p.x), grid_.CellY(p.y)); }

void RobotMap::Set(int ix, int iy, CellState state) {
  stamp_ = NextStamp();
  Touch(ix, iy);
  if (logodds_.Get(ix, iy) == kLatched) logodds_.Mutable(ix, iy) = static_cast<std::int8_t>(params_.clamp_logodds);
  const int target = state == CellState::kOccupied ? params_.clamp_logodds
                     : state == CellState::kFree   ? -params_.clamp_logodds
                                                   : 0;
  Add(ix, iy, target - logodds_.Get(ix, iy));
}

void RobotMap::SetSeen(int ix, int iy) {
  if (seen_.Get(ix, iy)) return;
  stamp_ = NextStamp();
  Touch(ix, iy);
  seen_.Mutable(ix, iy) = 1;
  ++seen_count_;
}

void RobotMap::Add(int ix, int iy, int delta) {
  if (logodds_.Get(ix, iy) == kLatched) return;
  Touch(ix, iy);
  std::int8_t& cell = logodds_.Mutable(ix, iy);
  const bool was_known = cell > params_.occupied_logodds || cell < params_.free_logodds;
  cell = static_cast<std::int8_t>(std::clamp(cell + delta, -params_.clamp_logodds, params_.clamp_logodds));
  const bool known = cell > params_.occupied_logodds || cell < params_.free_logodds;
  if (known != was_known) known_count_ += known ? 1 : static_cast<std::size_t>(-1);
}

void RobotMap::Integrate(const sim::Pose2& pose, const std::vector<float>& scan, double lidar_range_m) {
  stamp_ = NextStamp();
  const int n = static_cast<int>(scan.size());
  const double res = grid_.resolution_m;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double cover2 = params_.coverage_radius_m * params_.coverage_radius_m;
  // A cell that a return lands in is not cleared by the same scan's other beams grazing past
  // it: a wall face cuts cells, and those beams see only the free part of the cell.
  const double core = params_.clear_core * res;
  // Each beam's direction in the map frame (the beam's unit vector, rotated by the heading).
  thread_local std::vector<sim::Vec2> dirs;
  dirs.resize(static_cast<std::size_t>(n));
  const std::vector<sim::Vec2>& units = sim::World::BeamUnitVectors(n);
  for (int i = 0; i < n; ++i) dirs[static_cast<std::size_t>(i)] = sim::Rotate(units[static_cast<std::size_t>(i)], c, s);
  const int px = grid_.CellX(pose.x), py = grid_.CellY(pose.y);
  // Two kinds of change, on disjoint cells. Cells a return lands in get the hits (every beam's,
  // in beam order); no beam clears them in this scan. Every other cell a beam crosses on its way
  // gets at most one miss: one scan is one observation of a cell, however many beams cross it.
  // Whether a beam clears a cell depends only on that cell, so the misses are worked out first,
  // beam by beam, on a copy of the cells within the trace range (a flat window, so the walks
  // need no tile lookups), and written back; then the hits, beam by beam. Each cell sees the
  // same changes in the same order as if the beams were taken one at a time.
  thread_local std::vector<std::int8_t> local;   // the window's log-odds
  thread_local std::vector<std::uint8_t> flags;  // per window cell: kHit, kMissed, kChanged
  thread_local std::vector<std::int32_t> changed;
  thread_local std::vector<std::uint8_t> ended_inside;  // per beam: its walk ended inside the map
  constexpr std::uint8_t kHit = 1, kMissed = 2, kChanged = 4;
  ended_inside.assign(static_cast<std::size_t>(n), 0);
  if (grid_.Contains(px, py)) {
    // The window: every cell a walk can reach, i.e. within the longest trace of the pose's cell.
    double reach = 0.0;
    bool bounded = true;
    for (int i = 0; i < n; ++i) {
      const double trace = std::min(static_cast<double>(scan[static_cast<std::size_t>(i)]), params_.max_trace_m);
      if (!(trace <= params_.max_trace_m)) bounded = false;  // NaN: such a walk runs to the map's edge
      reach = std::max(reach, trace);
    }
    const int wr = bounded ? static_cast<int>(std::ceil(reach / res)) + 2 : std::max(grid_.nx, grid_.ny);
    const int wx0 = std::max(0, px - wr), wx1 = std::min(grid_.nx - 1, px + wr);
    const int wy0 = std::max(0, py - wr), wy1 = std::min(grid_.ny - 1, py + wr);
    const int ww = wx1 - wx0 + 1, wh = wy1 - wy0 + 1;
    local.resize(static_cast<std::size_t>(ww) * wh);
    flags.assign(static_cast<std::size_t>(ww) * wh, 0);
    changed.clear();
    // Plain pointers: the compiler need not reload the vectors' storage after each byte written.
    std::int8_t* const lo = local.data();
    std::uint8_t* const fl = flags.data();
    for (int y = wy0; y <= wy1; ++y) logodds_.CopyRow(wx0, wx1, y, lo + static_cast<std::size_t>(y - wy0) * ww);
    auto at = [&](int x, int y) { return static_cast<std::size_t>(y - wy0) * ww + (x - wx0); };
    for (int i = 0; i < n; ++i) {
      const double range = scan[static_cast<std::size_t>(i)];
      if (range >= lidar_range_m - 1e-3) continue;
      const sim::Vec2 dir = dirs[static_cast<std::size_t>(i)];
      const int hx = grid_.CellX(pose.x + dir.x * range), hy = grid_.CellY(pose.y + dir.y * range);
      if (hx >= wx0 && hx <= wx1 && hy >= wy0 && hy <= wy1) fl[at(hx, hy)] |= kHit;
    }
    const int occupied = params_.occupied_logodds, clamp = params_.clamp_logodds;
    const int gnx = grid_.nx, gny = grid_.ny;
    auto miss = [&](std::size_t k) {
      std::uint8_t& f = fl[k];
      if (f & kMissed) return;
      f |= kMissed;
      std::int8_t& l = lo[k];
      if (l == kLatched) return;
      l = static_cast<std::int8_t>(std::clamp(l + params_.miss_logodds, -clamp, clamp));
      if (!(f & kChanged)) {
        f |= kChanged;
        changed.push_back(static_cast<std::int32_t>(k));
      }
    };
    for (int i = 0; i < n; ++i) {
      const sim::Vec2 dir = dirs[static_cast<std::size_t>(i)];
      const double range = scan[static_cast<std::size_t>(i)];
      const double trace = std::min(range, params_.max_trace_m);
      // An occupied cell is cleared only by beams through its core: a beam grazing a wall passes
      // through the free part of the wall's cells, and would otherwise erode the wall (and open
      // phantom views through it) from far away.
      auto through_core = [&](int x, int y) {
        const sim::Vec2 d = grid_.Center(x, y) - pose.position();
        return std::fabs(dir.x * d.y - dir.y * d.x) < core;
      };
      // Walk the cells the beam crosses (Amanatides-Woo) up to the return.
      int ix = px, iy = py;
      const int step_x = dir.x > 0 ? 1 : -1, step_y = dir.y > 0 ? 1 : -1;
      double t_max_x = dir.x != 0 ? ((grid_.origin.x + (ix + (dir.x > 0)) * res) - pose.x) / dir.x : INFINITY;
      double t_max_y = dir.y != 0 ? ((grid_.origin.y + (iy + (dir.y > 0)) * res) - pose.y) / dir.y : INFINITY;
      const double t_dx = dir.x != 0 ? res / std::fabs(dir.x) : INFINITY, t_dy = dir.y != 0 ? res / std::fabs(dir.y) : INFINITY;
      const std::ptrdiff_t row_step = step_y * static_cast<std::ptrdiff_t>(ww);
      std::size_t k = at(ix, iy);  // at(ix, iy) all along
      while (ix >= 0 && iy >= 0 && ix < gnx && iy < gny) {  // grid_.Contains, from locals (no reloads)
        const double t_next = std::min(t_max_x, t_max_y);
        if (t_next >= trace) break;  // the return (or the trace limit) lies in this cell
        // Most cells a walk crosses were cleared by an earlier beam: nothing more can happen to
        // them in this scan (unless latched), so they are passed over at once.
        const std::uint8_t f = fl[k];
        if (!(f & kHit) && (!(f & kMissed) || lo[k] == kLatched) && (lo[k] <= occupied || through_core(ix, iy))) {
          // A latched cell is cleared only by close-range evidence, as it was made.
          if (lo[k] == kLatched && t_next <= params_.latch_range_m) {
            lo[k] = static_cast<std::int8_t>(clamp);
            if (!(fl[k] & kChanged)) {
              fl[k] |= kChanged;
              changed.push_back(static_cast<std::int32_t>(k));
            }
          }
          miss(k);
        }
        // The next cell: across the nearer of the two boundaries (both sums formed, one kept:
        // no branch, and the boundaries stay in registers).
        const bool across_x = t_max_x < t_max_y;
        const double next_x = t_max_x + t_dx, next_y = t_max_y + t_dy;
        ix += across_x ? step_x : 0;
        iy += across_x ? 0 : step_y;
        k += across_x ? static_cast<std::ptrdiff_t>(step_x) : row_step;
        t_max_x = across_x ? next_x : t_max_x;
        t_max_y = across_x ? t_max_y : next_y;
      }
      if (!grid_.Contains(ix, iy)) continue;
      ended_inside[static_cast<std::size_t>(i)] = 1;
      // Beyond the trace limit, the cell the trace ends in is crossed too (the return's own
      // cell aside: it is marked a hit).
      if (range > trace && !(fl[k] & kHit) && (lo[k] <= occupied || through_core(ix, iy))) miss(k);
    }
    for (const std::int32_t k : changed) {
      const int x = wx0 + k % ww, y = wy0 + k / ww;
      const std::int8_t now = lo[k], before = logodds_.Get(x, y);
      if (now == before) continue;
      const bool was_known = before > params_.occupied_logodds || before < params_.free_logodds;
      const bool known = now > params_.occupied_logodds || now < params_.free_logodds;
      if (known != was_known) known_count_ += known ? 1 : static_cast<std::size_t>(-1);
      Touch(x, y);
      logodds_.Mutable(x, y) = now;
    }
  }
  // The hits: walls are mapped at any range (free space only up to the trace limit).
  for (int i = 0; i < n; ++i) {
    if (!ended_inside[static_cast<std::size_t>(i)]) continue;
    const double range = scan[static_cast<std::size_t>(i)];
    if (!(range < lidar_range_m - 1e-3)) continue;
    const sim::Vec2 dir = dirs[static_cast<std::size_t>(i)];
    const int hx = grid_.CellX(pose.x + dir.x * range), hy = grid_.CellY(pose.y + dir.y * range);
    if (!grid_.Contains(hx, hy)) continue;
    Add(hx, hy, params_.hit_logodds);
    if (range <= params_.latch_range_m && logodds_.Get(hx, hy) != kLatched) {
      const bool was_known = logodds_.Get(hx, hy) > params_.occupied_logodds || logodds_.Get(hx, hy) < params_.free_logodds;
      Touch(hx, hy);
      logodds_.Mutable(hx, hy) = kLatched;
      if (!was_known) ++known_count_;
    }
  }
  // Believed coverage, by the definition of the metric itself (sim/coverage.h) applied to what
  // the robot has: a cell is covered once its centre lies within the coverage radius of the
  // estimated pose and no farther than the measured range of the beam nearest its bearing.
  const double radius = params_.coverage_radius_m;
  const int x0 = std::max(0, grid_.CellX(pose.x - radius)), x1 = std::min(grid_.nx - 1, grid_.CellX(pose.x + radius));
  const int y0 = std::max(0, grid_.CellY(pose.y - radius)), y1 = std::min(grid_.ny - 1, grid_.CellY(pose.y + radius));
  const double beams_per_rad = n / (2.0 * std::numbers::pi);
  thread_local std::vector<std::uint8_t> seen_row;  // each row's flags read at once
  seen_row.resize(static_cast<std::size_t>(std::max(0, x1 - x0 + 1)));
  for (int y = y0; y <= y1 && x0 <= x1; ++y) {
    seen_.CopyRow(x0, x1, y, seen_row.data());
    for (int x = x0; x <= x1; ++x) {
      if (seen_row[static_cast<std::size_t>(x - x0)]) continue;
      const sim::Vec2 d = grid_.Center(x, y) - pose.position();
      const double d2 = sim::Dot(d, d);
      if (d2 > cover2) continue;
      int beam = static_cast<int>(std::lround((sim::FastAtan2(d.y, d.x) - pose.theta + std::numbers::pi) * beams_per_rad)) % n;
      if (beam < 0) beam += n;
      if (std::sqrt(d2) > scan[static_cast<std::size_t>(beam)]) continue;
      Touch(x, y);
      seen_.Mutable(x, y) = 1;
      ++seen_count_;
    }
  }
}

}  // namespace mldm::planner
