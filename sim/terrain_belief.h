/// @file
/// What the robot believes about the ground: per terrain cell, the inverse-variance fusion of
/// every noisy feature measurement so far, and the perceived risk as the CVaR of the risk
/// under that Gaussian belief (sim/terrain.h).
#pragma once

#include <span>

#include "sim/grid.h"
#include "sim/params.h"
#include "sim/rng.h"
#include "sim/scenario.h"

namespace mldm::sim {
struct SensorDisturbance;
}

namespace mldm::sim {

class World;

struct FeatureBelief {
  float slope_rad = 0.0f;
  float step_m = 0.0f;
  float roughness_m = 0.0f;
  /// Sum of measurement weights w = 1 / (1 + r / r_ref)^2; each feature's variance is
  /// base_noise^2 / weight. Zero: never observed.
  float weight = 0.0f;
  float risk = 1.0f;  ///< the perceived risk under the belief's own sensor parameters, kept by Fuse
  bool operator==(const FeatureBelief&) const = default;
};

class TerrainBelief {
 public:
  TerrainBelief() = default;
  explicit TerrainBelief(const GridSpec& terrain_grid, const TerrainSensorParams& params = {})
      : grid_(terrain_grid), params_(params), cells_(grid_.nx, grid_.ny, {}) {}

  /// Measures every terrain cell within range and in line of sight (given the noiseless scan
  /// taken at `pose`) and fuses the measurements. Returns the number of cells measured. A
  /// disturbance, when given, biases the measurements and under-reports hidden hazards.
  std::size_t Observe(const World& world, const Pose2& pose, std::span<const float> true_ranges, Rng& rng,
                      const SensorDisturbance* disturbance = nullptr);

  /// Fuses one measurement of a cell's features with weight w (sim/terrain_belief.cpp).
  void Fuse(int ix, int iy, const TerrainFeatures& measured, double w);

  const GridSpec& grid() const { return grid_; }
  FeatureBelief At(int ix, int iy) const { return cells_.Get(ix, iy); }
  bool Observed(int ix, int iy) const { return cells_.Get(ix, iy).weight > 0.0f; }
  /// CVaR_alpha of the risk under the belief; 1 for a cell never observed (unknown is unsafe).
  double PerceivedRisk(int ix, int iy, const TerrainSensorParams& p) const;
  /// The same under the parameters the belief was made with (params()), kept up to date by
  /// Fuse: a lookup, not a CVaR evaluation.
  float CachedRisk(int ix, int iy) const { return cells_.Get(ix, iy).risk; }
  const TerrainSensorParams& params() const { return params_; }

  const TiledGrid<FeatureBelief, 4>& cells() const { return cells_; }

 private:
  GridSpec grid_;
  TerrainSensorParams params_;
  TiledGrid<FeatureBelief, 4> cells_;
};

}  // namespace mldm::sim
