/// @file
/// The ground: a field of risk features and drop-offs, the true traversal risk that follows from
/// them, and the CVaR of that risk under a Gaussian belief over the features (the perceived
/// risk, in the manner of STEP, Fan et al. 2021, cited by the paper in Section IV-C).
#pragma once

#include <cstdint>
#include <vector>

#include "sim/grid.h"
#include "sim/scenario.h"

namespace mldm::sim {

/// Risk r(f) = clamp(slope/slope_crit + step/step_crit + roughness/roughness_crit, 0, 1):
/// each feature alone at its critical value makes the ground untraversable (risk 1).
struct RiskModel {
  double slope_crit_rad = 0.6;   ///< about 34 degrees
  double step_crit_m = 0.35;
  double roughness_crit_m = 0.2;
  bool operator==(const RiskModel&) const = default;
};

double TrueRisk(const TerrainFeatures& f, const RiskModel& m);

/// CVaR at level alpha (the mean of the worst 1 - alpha tail) of clamp(X, 0, 1) for
/// X ~ N(mean, sigma^2); exact closed form. sigma = 0 gives clamp(mean, 0, 1).
double ClampedGaussianCvar(double mean, double sigma, double alpha);

class TerrainField {
 public:
  TerrainField() = default;
  explicit TerrainField(const ScenarioSpec& spec);

  const GridSpec& grid() const { return grid_; }
  const TerrainFeatures& FeaturesAtCell(int ix, int iy) const { return features_[grid_.Index(ix, iy)]; }
  bool LethalCell(int ix, int iy) const { return lethal_[grid_.Index(ix, iy)] != 0; }
  /// Features and lethal flag at a world point; outside the grid the default ground.
  const TerrainFeatures& FeaturesAt(Vec2 p) const;
  bool IsLethal(Vec2 p) const;
  /// Exact distance from p to the nearest lethal cell (its square), capped at cap_m.
  double DistanceToLethal(Vec2 p, double cap_m) const;
  std::size_t LethalCellCount() const { return lethal_count_; }

 private:
  GridSpec grid_;
  TerrainFeatures default_;
  std::vector<TerrainFeatures> features_;
  std::vector<std::uint8_t> lethal_;
  std::vector<float> lethal_distance_m_;  ///< from each cell centre to the nearest lethal centre
  std::size_t lethal_count_ = 0;
};

/// Exact Euclidean distance transform of a binary grid: for each cell, the distance in cells
/// from its centre to the nearest set cell's centre, float(sqrt(least squared distance)) exactly;
/// +inf when no cell is set. With `bound_cells` > 0, distances of bound_cells or more are all
/// reported as exactly bound_cells (and a grid with no set cell is bound_cells everywhere):
/// every value below the bound is still exact, and the work per cell is O(bound) instead of
/// O(distance), which is what open or unmapped space costs without it.
std::vector<float> DistanceTransform(const std::vector<std::uint8_t>& set, int nx, int ny, int bound_cells = 0);

}  // namespace mldm::sim
