#include "sim/ray_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mldm::sim {

RayGrid::RayGrid(std::vector<Segment> segments, std::vector<Circle> circles, Vec2 lo, Vec2 hi, double cell_m)
    : segments_(std::move(segments)), circles_(std::move(circles)) {
  // Pad so that every primitive touching the bounds is inside the grid.
  const Vec2 pad{cell_m, cell_m};
  grid_ = GridSpec::Covering(lo - pad, hi + pad, cell_m);
  std::vector<std::vector<std::uint32_t>> cells(grid_.size());
  const double eps = 1e-9;
  auto clamp_x = [&](double x) { return std::clamp(grid_.CellX(x), 0, grid_.nx - 1); };
  auto clamp_y = [&](double y) { return std::clamp(grid_.CellY(y), 0, grid_.ny - 1); };
  for (std::uint32_t i = 0; i < segments_.size(); ++i) {
    const Segment& s = segments_[i];
    const int x0 = clamp_x(std::min(s.a.x, s.b.x) - eps), x1 = clamp_x(std::max(s.a.x, s.b.x) + eps);
    const int y0 = clamp_y(std::min(s.a.y, s.b.y) - eps), y1 = clamp_y(std::max(s.a.y, s.b.y) + eps);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 c = grid_.Center(x, y);
        const Vec2 h{cell_m / 2 + eps, cell_m / 2 + eps};
        if (SegmentMeetsBox(s.a, s.b, c - h, c + h)) cells[grid_.Index(x, y)].push_back(i);
      }
  }
  for (std::uint32_t i = 0; i < circles_.size(); ++i) {
    const Circle& c = circles_[i];
    const int x0 = clamp_x(c.center.x - c.radius - eps), x1 = clamp_x(c.center.x + c.radius + eps);
    const int y0 = clamp_y(c.center.y - c.radius - eps), y1 = clamp_y(c.center.y + c.radius + eps);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 ctr = grid_.Center(x, y);
        if (PointAabbDistance(c.center, ctr - Vec2{cell_m / 2, cell_m / 2}, ctr + Vec2{cell_m / 2, cell_m / 2}) <=
            c.radius + eps)
          cells[grid_.Index(x, y)].push_back(i | kCircleBit);
      }
  }
  edges_.reserve(segments_.size());
  for (const Segment& e : segments_) edges_.push_back(e.b - e.a);
  cell_start_.resize(grid_.size() + 1, 0);
  for (std::size_t i = 0; i < cells.size(); ++i) cell_start_[i + 1] = cell_start_[i] + static_cast<std::uint32_t>(cells[i].size());
  items_.reserve(cell_start_.back());
  for (const auto& c : cells) items_.insert(items_.end(), c.begin(), c.end());
}

double RayGrid::HitInCell(std::size_t cell, Vec2 o, Vec2 d, double best) const {
  const std::uint32_t* const end = items_.data() + cell_start_[cell + 1];
  for (const std::uint32_t* it = items_.data() + cell_start_[cell]; it != end; ++it) {
    const std::uint32_t item = *it;
    if (item & kCircleBit) {
      const auto t = RayCircle(o, d, circles_[item & ~kCircleBit]);
      if (t && *t < best) best = *t;
      continue;
    }
    // RaySegment(o, d, segments_[item]), with the segment's b - a formed once at construction
    // (a miss is +infinity, never below best).
    const double t = RayEdgeDistance(o, d, segments_[item].a, edges_[item]);
    if (t < best) best = t;
  }
  return best;
}

double RayGrid::Cast(Vec2 o, Vec2 d, double max_range) const {
  const double res = grid_.resolution_m;
  int ix = grid_.CellX(o.x), iy = grid_.CellY(o.y);
  if (!grid_.Contains(ix, iy)) return 0.0;  // outside the world: blind
  // Amanatides-Woo traversal.
  const int step_x = d.x > 0 ? 1 : -1, step_y = d.y > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double next_x = grid_.origin.x + (ix + (d.x > 0 ? 1 : 0)) * res;
  const double next_y = grid_.origin.y + (iy + (d.y > 0 ? 1 : 0)) * res;
  double t_max_x = d.x != 0.0 ? (next_x - o.x) / d.x : kInf;
  double t_max_y = d.y != 0.0 ? (next_y - o.y) / d.y : kInf;
  const double t_delta_x = d.x != 0.0 ? res / std::fabs(d.x) : kInf;
  const double t_delta_y = d.y != 0.0 ? res / std::fabs(d.y) : kInf;
  double best = max_range;
  while (true) {
    best = HitInCell(grid_.Index(ix, iy), o, d, best);
    const double t_exit = std::min(t_max_x, t_max_y);
    if (best <= t_exit || t_exit >= max_range) return best;
    if (t_max_x < t_max_y) {
      ix += step_x;
      t_max_x += t_delta_x;
    } else {
      iy += step_y;
      t_max_y += t_delta_y;
    }
    if (!grid_.Contains(ix, iy)) return best;
  }
}

bool RayGrid::Blocked(Vec2 a, Vec2 b) const {
  const Vec2 ab = b - a;
  const double len = Norm(ab);
  if (len == 0.0) return false;
  return Cast(a, ab * (1.0 / len), len) < len;
}

}  // namespace mldm::sim
