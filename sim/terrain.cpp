#include "sim/terrain.h"

#include "sim/occupancy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mldm::sim {

double TrueRisk(const TerrainFeatures& f, const RiskModel& m) {
  const double r = f.slope_rad / m.slope_crit_rad + f.step_m / m.step_crit_m + f.roughness_m / m.roughness_crit_m;
  return std::clamp(r, 0.0, 1.0);
}

namespace {
double Phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double SmallPhi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }

// Inverse of the standard normal CDF (Acklam's rational approximation refined by one
// Halley step; accurate to ~1e-15 in double).
double PhiInverse(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p > 1 - 0.02425) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  const double e = Phi(x) - p;
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}
}  // namespace

double ClampedGaussianCvar(double mean, double sigma, double alpha) {
  if (!(sigma > 0.0)) return std::clamp(mean, 0.0, 1.0);
  // clamp is monotone, so the upper (1 - alpha) tail of clamp(X) is clamp of X's tail above
  // q = VaR_alpha(X). Integrate clamp(x) f(x) over [q, inf) piecewise: x on [q, 1], 1 above 1.
  // VaR's quantile depends on alpha alone, and a run asks with one alpha: keep the last one's,
  // with Phi and phi there (z0 is the quantile whenever the mean is not far below 0).
  thread_local double last_alpha = std::numeric_limits<double>::quiet_NaN(), last_za = 0.0, phi_za = 0.0, small_za = 0.0;
  if (!(alpha == last_alpha)) {
    last_za = PhiInverse(alpha);
    phi_za = Phi(last_za);
    small_za = SmallPhi(last_za);
    last_alpha = alpha;
  }
  const double za = last_za;
  const auto phi = [&](double z) { return z == za ? phi_za : Phi(z); };
  const auto small_phi = [&](double z) { return z == za ? small_za : SmallPhi(z); };
  const double tail = 1.0 - alpha;
  const double z1 = (1.0 - mean) / sigma;
  const double z0 = std::max(za, (0.0 - mean) / sigma);  // below 0 the clamp gives 0
  double integral = 0.0;
  double phi_z1 = 0.0;
  bool have_phi_z1 = false;
  if (z1 > z0) {
    // integral of (mean + sigma z) phi(z) dz over [z0, z1]
    phi_z1 = Phi(z1);
    have_phi_z1 = true;
    integral += mean * (phi_z1 - phi(z0)) + sigma * (small_phi(z0) - SmallPhi(z1));
  }
  const double upper = std::max(z1, za);
  integral += 1.0 * (1.0 - (have_phi_z1 && upper == z1 ? phi_z1 : phi(upper)));
  return std::clamp(integral / tail, 0.0, 1.0);
}

std::vector<float> DistanceTransform(const std::vector<std::uint8_t>& set, int nx, int ny, int bound_cells) {
  const std::size_t n = static_cast<std::size_t>(nx) * ny;
  const bool bounded = bound_cells > 0;
  std::vector<float> dist(n, bounded ? static_cast<float>(bound_cells) : std::numeric_limits<float>::infinity());
  if (std::find_if(set.begin(), set.begin() + static_cast<std::ptrdiff_t>(n), [](std::uint8_t v) { return v != 0; }) ==
      set.begin() + static_cast<std::ptrdiff_t>(n))
    return dist;  // nothing set: infinity (or the bound) everywhere
  // Exact squared distances in integers. First along each column: the distance to the nearest
  // set cell in the column (kFar where there is none, or where it is the bound or more), by a
  // sweep up and a sweep down.
  const std::int64_t kFar = bounded ? std::int64_t{bound_cells} : static_cast<std::int64_t>(nx) + ny + 1;
  thread_local std::vector<std::int64_t> col;
  col.assign(n, kFar);
  for (int x = 0; x < nx; ++x)
    if (set[static_cast<std::size_t>(x)]) col[static_cast<std::size_t>(x)] = 0;
  for (int y = 1; y < ny; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * nx;
    for (int x = 0; x < nx; ++x)
      col[row + x] = set[row + x] ? 0 : std::min(kFar, col[row - nx + x] + 1);
  }
  for (int y = ny - 2; y >= 0; --y) {
    const std::size_t row = static_cast<std::size_t>(y) * nx;
    for (int x = 0; x < nx; ++x) col[row + x] = std::min(col[row + x], col[row + nx + x] + 1);
  }
  // Then along each row: the least (x - u)^2 + col(u)^2 over the row's cells u, searched outward
  // from x and stopped once (x - u)^2 alone reaches the best found (every farther u is worse).
  // Unbounded, some column holds a set cell, so every row has a finite candidate and the minimum
  // is exact. Bounded, the search starts from bound^2: a least squared distance below it comes
  // from columns nearer than the bound, whose col values are exact, so it is found exactly;
  // otherwise every candidate is bound^2 or more and the cell gets the bound.
  const std::int64_t cap = kFar * kFar;
  thread_local std::vector<std::int64_t> sq;
  sq.resize(static_cast<std::size_t>(nx));
  for (int y = 0; y < ny; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * nx;
    for (int x = 0; x < nx; ++x) sq[static_cast<std::size_t>(x)] = col[row + x] * col[row + x];
    for (int x = 0; x < nx; ++x) {
      std::int64_t best = bounded ? std::min(cap, sq[static_cast<std::size_t>(x)]) : sq[static_cast<std::size_t>(x)];
      for (std::int64_t d = 1; d * d < best; ++d) {
        const std::int64_t dd = d * d;
        if (x - d >= 0) best = std::min(best, dd + sq[static_cast<std::size_t>(x - d)]);
        if (x + d < nx) best = std::min(best, dd + sq[static_cast<std::size_t>(x + d)]);
        if (x - d < 0 && x + d >= nx) break;
      }
      dist[row + x] = static_cast<float>(std::sqrt(static_cast<double>(best)));
    }
  }
  return dist;
}

TerrainField::TerrainField(const ScenarioSpec& spec) {
  grid_ = GridSpec::Covering(spec.bounds_min, spec.bounds_max, spec.terrain_resolution_m);
  default_ = spec.terrain_default;
  features_.assign(grid_.size(), spec.terrain_default);
  lethal_.assign(grid_.size(), 0);
  for (const auto& mask : spec.terrain_masks) {
    const OccupancyGrid& g = *mask.grid;
    Vec2 mlo, mhi;
    g.Bounds(mlo, mhi);
    const int mx0 = std::max(0, grid_.CellX(mlo.x)), mx1 = std::min(grid_.nx - 1, grid_.CellX(mhi.x));
    const int my0 = std::max(0, grid_.CellY(mlo.y)), my1 = std::min(grid_.ny - 1, grid_.CellY(mhi.y));
    for (int y = my0; y <= my1; ++y)
      for (int x = mx0; x <= mx1; ++x) {
        int i = 0, j = 0;
        if (!g.CellAt(grid_.Center(x, y), i, j)) continue;
        const int v = g.At(i, j);
        const std::size_t k = grid_.Index(x, y);
        if (mask.feature == "lethal") {
          if (v >= mask.lethal_min) lethal_[k] = 1;
          continue;
        }
        if (v <= 0) continue;
        const double value = mask.from + (mask.to - mask.from) * v / 100.0;
        if (mask.feature == "slope_rad") features_[k].slope_rad = value;
        else if (mask.feature == "step_m") features_[k].step_m = value;
        else features_[k].roughness_m = value;
      }
  }
  for (const auto& region : spec.terrain) {
    const Aabb box = BoundsOf(region.shape);
    const int x0 = std::max(0, grid_.CellX(box.lo.x)), x1 = std::min(grid_.nx - 1, grid_.CellX(box.hi.x));
    const int y0 = std::max(0, grid_.CellY(box.lo.y)), y1 = std::min(grid_.ny - 1, grid_.CellY(box.hi.y));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if (!PointInShape(region.shape, grid_.Center(x, y))) continue;
        features_[grid_.Index(x, y)] = region.features;
        lethal_[grid_.Index(x, y)] = region.lethal ? 1 : 0;
      }
  }
  lethal_count_ = static_cast<std::size_t>(std::count(lethal_.begin(), lethal_.end(), 1));
  lethal_distance_m_ = DistanceTransform(lethal_, grid_.nx, grid_.ny);
  for (float& d : lethal_distance_m_) d *= static_cast<float>(grid_.resolution_m);
}

const TerrainFeatures& TerrainField::FeaturesAt(Vec2 p) const {
  const int x = grid_.CellX(p.x), y = grid_.CellY(p.y);
  return grid_.Contains(x, y) ? features_[grid_.Index(x, y)] : default_;
}

bool TerrainField::IsLethal(Vec2 p) const {
  const int x = grid_.CellX(p.x), y = grid_.CellY(p.y);
  return grid_.Contains(x, y) && lethal_[grid_.Index(x, y)] != 0;
}

double TerrainField::DistanceToLethal(Vec2 p, double cap_m) const {
  if (lethal_count_ == 0) return cap_m;
  int cx = std::clamp(grid_.CellX(p.x), 0, grid_.nx - 1), cy = std::clamp(grid_.CellY(p.y), 0, grid_.ny - 1);
  const double res = grid_.resolution_m;
  // The transform gives centre-to-centre distance; the exact point-to-square distance differs
  // from it by at most one cell diagonal, so search exactly only when it could be under the cap.
  const double approx = lethal_distance_m_[grid_.Index(cx, cy)];
  const double slack = res * std::numbers::sqrt2 + PointAabbDistance(p, grid_.Center(cx, cy) - Vec2{res / 2, res / 2},
                                                                     grid_.Center(cx, cy) + Vec2{res / 2, res / 2});
  if (approx - slack >= cap_m) return cap_m;
  const double reach = std::min(approx + slack, cap_m + slack);
  const int r = static_cast<int>(std::ceil(reach / res)) + 1;
  double best = cap_m;
  for (int y = std::max(0, cy - r); y <= std::min(grid_.ny - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(grid_.nx - 1, cx + r); ++x) {
      if (!lethal_[grid_.Index(x, y)]) continue;
      const Vec2 lo{grid_.origin.x + x * res, grid_.origin.y + y * res};
      best = std::min(best, PointAabbDistance(p, lo, lo + Vec2{res, res}));
    }
  return best;
}

}  // namespace mldm::sim
