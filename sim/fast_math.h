/// @file
/// Deterministic fast approximations used on hot paths (our own code, so every platform
/// computes the same bits).
#pragma once

#include <cmath>
#include <numbers>

namespace mldm::sim {

/// atan2 with absolute error below 1e-5 rad: octant reduction and an odd minimax polynomial
/// for atan on [0, 1]. Used to find which LiDAR beam covers a cell (beams are 1e-2 rad apart).
inline double FastAtan2(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
  if (mx == 0.0) return 0.0;
  const double a = mn / mx;
  const double s = a * a;
  double r = ((((((-0.0040540580 * s + 0.0218612288) * s - 0.0559098861) * s + 0.0964200441) * s - 0.1390853351) * s +
               0.1994653599) * s - 0.3332985605) * s * a + a;
  if (ay > ax) r = std::numbers::pi / 2 - r;
  if (x < 0.0) r = std::numbers::pi - r;
  return y < 0.0 ? -r : r;
}

}  // namespace mldm::sim
