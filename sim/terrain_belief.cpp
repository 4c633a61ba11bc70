#include "sim/terrain_belief.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/episode.h"
#include "sim/fast_math.h"
#include "sim/world.h"

namespace mldm::sim {

std::size_t TerrainBelief::Observe(const World& world, const Pose2& pose, std::span<const float> true_ranges, Rng& rng,
                                   const SensorDisturbance* disturbance) {
  const TerrainSensorParams& p = world.params().terrain_sensor;
  const TerrainField& truth = world.terrain();
  const int n = static_cast<int>(true_ranges.size());
  const double range = p.range_m;
  const int x0 = std::max(0, grid_.CellX(pose.x - range)), x1 = std::min(grid_.nx - 1, grid_.CellX(pose.x + range));
  const int y0 = std::max(0, grid_.CellY(pose.y - range)), y1 = std::min(grid_.ny - 1, grid_.CellY(pose.y + range));
  const double beams_per_rad = n / (2.0 * std::numbers::pi);
  std::size_t measured = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const Vec2 c = grid_.Center(x, y);
      const double dx = c.x - pose.x, dy = c.y - pose.y;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d > range) continue;
      const double rel = FastAtan2(dy, dx) - pose.theta + std::numbers::pi;
      int beam = static_cast<int>(std::lround(rel * beams_per_rad)) % n;
      if (beam < 0) beam += n;
      if (d > true_ranges[static_cast<std::size_t>(beam)]) continue;
      const double scale = 1.0 + d / p.noise_range_ref_m;
      const TerrainFeatures& f = truth.FeaturesAtCell(x, y);
      if (disturbance) {
        // The same draws as below, so a zero disturbance changes nothing.
        double keep = 1.0;
        if (truth.LethalCell(x, y))
          for (const auto& h : disturbance->hidden)
            if (Norm(c - h.center) <= h.radius_m) keep = std::min(keep, 1.0 - h.underreport);
        const double b = disturbance->terrain_bias;
        const double m_slope = keep * f.slope_rad + p.slope_noise_rad * scale * (rng.Normal() + b);
        const double m_step = keep * f.step_m + p.step_noise_m * scale * (rng.Normal() + b);
        const double m_rough = keep * f.roughness_m + p.roughness_noise_m * scale * (rng.Normal() + b);
        Fuse(x, y, {m_slope, m_step, m_rough}, 1.0 / (scale * scale));
        ++measured;
        continue;
      }
      const double m_slope = f.slope_rad + p.slope_noise_rad * scale * rng.Normal();
      const double m_step = f.step_m + p.step_noise_m * scale * rng.Normal();
      const double m_rough = f.roughness_m + p.roughness_noise_m * scale * rng.Normal();
      Fuse(x, y, {m_slope, m_step, m_rough}, 1.0 / (scale * scale));
      ++measured;
    }
  }
  return measured;
}

void TerrainBelief::Fuse(int ix, int iy, const TerrainFeatures& m, double w) {
  FeatureBelief& b = cells_.Mutable(ix, iy);
  const double total = b.weight + w;
  b.slope_rad = static_cast<float>((b.slope_rad * b.weight + m.slope_rad * w) / total);
  b.step_m = static_cast<float>((b.step_m * b.weight + m.step_m * w) / total);
  b.roughness_m = static_cast<float>((b.roughness_m * b.weight + m.roughness_m * w) / total);
  b.weight = static_cast<float>(total);
  b.risk = static_cast<float>(PerceivedRisk(ix, iy, params_));
}

double TerrainBelief::PerceivedRisk(int ix, int iy, const TerrainSensorParams& p) const {
  const FeatureBelief& b = cells_.Get(ix, iy);
  if (b.weight <= 0.0f) return 1.0;
  const RiskModel& m = p.risk;
  // The risk is linear in the features before the clamp, so under independent Gaussian
  // beliefs it is Gaussian with these moments.
  const double mean = b.slope_rad / m.slope_crit_rad + b.step_m / m.step_crit_m + b.roughness_m / m.roughness_crit_m;
  const double var = (std::pow(p.slope_noise_rad / m.slope_crit_rad, 2) + std::pow(p.step_noise_m / m.step_crit_m, 2) +
                      std::pow(p.roughness_noise_m / m.roughness_crit_m, 2)) /
                     b.weight;
  return ClampedGaussianCvar(mean, std::sqrt(var), p.cvar_alpha);
}

}  // namespace mldm::sim
