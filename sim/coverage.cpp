#include "sim/coverage.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/fast_math.h"

namespace mldm::sim {

std::size_t CoverageMap::Update(const Pose2& pose, std::span<const float> true_ranges, double radius_m) {
  const int n = static_cast<int>(true_ranges.size());
  const double res = grid_.resolution_m;
  const int x0 = std::max(0, grid_.CellX(pose.x - radius_m)), x1 = std::min(grid_.nx - 1, grid_.CellX(pose.x + radius_m));
  const int y0 = std::max(0, grid_.CellY(pose.y - radius_m)), y1 = std::min(grid_.ny - 1, grid_.CellY(pose.y + radius_m));
  const double r2 = radius_m * radius_m;
  const double beams_per_rad = n / (2.0 * std::numbers::pi);
  std::size_t added = 0;
  // Each row's cells read at once (a tile lookup per tile, not per cell).
  thread_local std::vector<std::uint8_t> row;
  row.resize(static_cast<std::size_t>(std::max(0, x1 - x0 + 1)));
  for (int y = y0; y <= y1 && x0 <= x1; ++y) {
    const double dy = grid_.origin.y + (y + 0.5) * res - pose.y;
    cells_.CopyRow(x0, x1, y, row.data());
    for (int x = x0; x <= x1; ++x) {
      const double dx = grid_.origin.x + (x + 0.5) * res - pose.x;
      const double d2 = dx * dx + dy * dy;
      if (d2 > r2 || row[static_cast<std::size_t>(x - x0)]) continue;
      // Beam i points at pose.theta - pi + i * 2pi/n; take the beam nearest the cell.
      const double rel = FastAtan2(dy, dx) - pose.theta + std::numbers::pi;
      int beam = static_cast<int>(std::lround(rel * beams_per_rad)) % n;
      if (beam < 0) beam += n;
      if (std::sqrt(d2) > true_ranges[static_cast<std::size_t>(beam)]) continue;
      cells_.Mutable(x, y) = 1;
      ++added;
    }
  }
  covered_ += added;
  return added;
}

}  // namespace mldm::sim
