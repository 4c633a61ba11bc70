/// @file
/// Ground-truth coverage, the paper's metric: a cell of the coverage grid counts as covered
/// once its centre is within the coverage radius of the robot and in its line of sight.
#pragma once

#include <cstdint>
#include <span>

#include "sim/grid.h"

namespace mldm::sim {

class CoverageMap {
 public:
  CoverageMap() = default;
  explicit CoverageMap(const GridSpec& grid) : grid_(grid), cells_(grid.nx, grid.ny, 0) {}

  /// Marks the cells seen from `pose` given the noiseless ranges of a scan taken there
  /// (beam i at pose.theta + World::BeamAngle(i, n)). Returns the number of new cells.
  std::size_t Update(const Pose2& pose, std::span<const float> true_ranges, double radius_m);

  bool Covered(int ix, int iy) const { return cells_.Get(ix, iy) != 0; }
  std::size_t covered_cells() const { return covered_; }
  double CoveredM2() const { return static_cast<double>(covered_) * grid_.CellArea(); }
  const GridSpec& grid() const { return grid_; }
  const TiledGrid<std::uint8_t>& cells() const { return cells_; }

 private:
  GridSpec grid_;
  TiledGrid<std::uint8_t> cells_;
  std::size_t covered_ = 0;
};

}  // namespace mldm::sim
