#include "planner/robot_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <numbers>

#include "sim/fast_math.h"
#include "sim/world.h"

namespace mldm::planner {

RobotMap::RobotMap(sim::Vec2 lo, sim::Vec2 hi, const MapParams& params)
    : grid_(sim::GridSpec::Covering(lo, hi, params.resolution_m)),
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
  // Per-scan marks in a scratch grid (per thread, not part of the map): the cells a return
  // lands in, and the cells already cleared once by this scan. One scan is one observation of a
  // cell, however many beams cross it.
  thread_local std::vector<std::uint32_t> hit_mark, miss_mark;
  thread_local std::uint32_t scan_id = 0;
  if (hit_mark.size() != grid_.size() || ++scan_id == 0) {
    hit_mark.assign(grid_.size(), 0);
    miss_mark.assign(grid_.size(), 0);
    scan_id = 1;
  }
  // Each beam's direction in the map frame (the beam's unit vector, rotated by the heading).
  thread_local std::vector<sim::Vec2> dirs;
  dirs.resize(static_cast<std::size_t>(n));
  const std::vector<sim::Vec2>& units = sim::World::BeamUnitVectors(n);
  for (int i = 0; i < n; ++i) dirs[static_cast<std::size_t>(i)] = sim::Rotate(units[static_cast<std::size_t>(i)], c, s);
  for (int i = 0; i < n; ++i) {
    const double range = scan[static_cast<std::size_t>(i)];
    if (range >= lidar_range_m - 1e-3) continue;
    const sim::Vec2 dir = dirs[static_cast<std::size_t>(i)];
    const int hx = grid_.CellX(pose.x + dir.x * range), hy = grid_.CellY(pose.y + dir.y * range);
    if (grid_.Contains(hx, hy)) hit_mark[grid_.Index(hx, hy)] = scan_id;
  }
  auto is_hit = [&](int x, int y) { return hit_mark[grid_.Index(x, y)] == scan_id; };
  auto miss = [&](int x, int y) {
    std::uint32_t& m = miss_mark[grid_.Index(x, y)];
    if (m == scan_id) return;
    m = scan_id;
    Add(x, y, params_.miss_logodds);
  };
  for (int i = 0; i < n; ++i) {
    const sim::Vec2 dir = dirs[static_cast<std::size_t>(i)];
    const double range = scan[static_cast<std::size_t>(i)];
    const bool hit = range < lidar_range_m - 1e-3;
    const double trace = std::min(range, params_.max_trace_m);
    // An occupied cell is cleared only by beams through its core: a beam grazing a wall passes
    // through the free part of the wall's cells, and would otherwise erode the wall (and open
    // phantom views through it) from far away.
    auto through_core = [&](int x, int y) {
      const sim::Vec2 d = grid_.Center(x, y) - pose.position();
      return std::fabs(dir.x * d.y - dir.y * d.x) < core;
    };
    // Walk the cells the beam crosses (Amanatides-Woo) up to the return.
    int ix = grid_.CellX(pose.x), iy = grid_.CellY(pose.y);
    const int step_x = dir.x > 0 ? 1 : -1, step_y = dir.y > 0 ? 1 : -1;
    double t_max_x = dir.x != 0 ? ((grid_.origin.x + (ix + (dir.x > 0)) * res) - pose.x) / dir.x : INFINITY;
    double t_max_y = dir.y != 0 ? ((grid_.origin.y + (iy + (dir.y > 0)) * res) - pose.y) / dir.y : INFINITY;
    const double t_dx = dir.x != 0 ? res / std::fabs(dir.x) : INFINITY, t_dy = dir.y != 0 ? res / std::fabs(dir.y) : INFINITY;
    while (grid_.Contains(ix, iy)) {
      const double t_next = std::min(t_max_x, t_max_y);
      if (t_next >= trace) break;  // the return (or the trace limit) lies in this cell
      if (!is_hit(ix, iy) && (logodds_.Get(ix, iy) <= params_.occupied_logodds || through_core(ix, iy))) {
        // A latched cell is cleared only by close-range evidence, as it was made.
        if (logodds_.Get(ix, iy) == kLatched && t_next <= params_.latch_range_m) {
          Touch(ix, iy);
          logodds_.Mutable(ix, iy) = static_cast<std::int8_t>(params_.clamp_logodds);
        }
        miss(ix, iy);
      }
      if (t_max_x < t_max_y) {
        ix += step_x;
        t_max_x += t_dx;
      } else {
        iy += step_y;
        t_max_y += t_dy;
      }
    }
    if (!grid_.Contains(ix, iy)) continue;
    int hx = -1, hy = -1;
    if (hit) {  // walls are mapped at any range; free space only up to the trace limit
      hx = grid_.CellX(pose.x + dir.x * range);
      hy = grid_.CellY(pose.y + dir.y * range);
      if (grid_.Contains(hx, hy)) {
        Add(hx, hy, params_.hit_logodds);
        if (range <= params_.latch_range_m && logodds_.Get(hx, hy) != kLatched) {
          const bool was_known = logodds_.Get(hx, hy) > params_.occupied_logodds || logodds_.Get(hx, hy) < params_.free_logodds;
          Touch(hx, hy);
          logodds_.Mutable(hx, hy) = kLatched;
          if (!was_known) ++known_count_;
        }
      }
    }
    if ((ix != hx || iy != hy) && range > trace && !is_hit(ix, iy) &&
        (logodds_.Get(ix, iy) <= params_.occupied_logodds || through_core(ix, iy)))
      miss(ix, iy);
  }
  // Believed coverage, by the definition of the metric itself (sim/coverage.h) applied to what
  // the robot has: a cell is covered once its centre lies within the coverage radius of the
  // estimated pose and no farther than the measured range of the beam nearest its bearing.
  const double radius = params_.coverage_radius_m;
  const int x0 = std::max(0, grid_.CellX(pose.x - radius)), x1 = std::min(grid_.nx - 1, grid_.CellX(pose.x + radius));
  const int y0 = std::max(0, grid_.CellY(pose.y - radius)), y1 = std::min(grid_.ny - 1, grid_.CellY(pose.y + radius));
  const double beams_per_rad = n / (2.0 * std::numbers::pi);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      if (seen_.Get(x, y)) continue;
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

}  // namespace mldm::planner
