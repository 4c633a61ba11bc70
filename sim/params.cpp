#include "sim/params.h"

#include <cmath>
#include <sstream>
#include <string>

#include "sim/input.h"

namespace mldm::sim {

namespace {
std::string Text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
void RequirePositive(const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) throw InputError("params", field, Text(v), "must be a positive number");
}
void RequireNonNegative(const char* field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) throw InputError("params", field, Text(v), "must be a non-negative number");
}
int WholeRatio(const char* field, double num, double den) {
  const double r = num / den;
  const long n = std::lround(r);
  if (n < 1 || std::fabs(r - static_cast<double>(n)) > 1e-9)
    throw InputError("params", field, Text(den), "must divide " + Text(num) + " Hz into a whole number");
  return static_cast<int>(n);
}
}  // namespace

int SimParams::TicksPerScan() const { return WholeRatio("lidar.rate_hz", tick_hz, lidar.rate_hz); }
int SimParams::ScansPerTerrainUpdate() const {
  return WholeRatio("terrain_sensor.rate_hz", lidar.rate_hz, terrain_sensor.rate_hz);
}

void RegisterSimParams(ConfigRegistry& r, SimParams& p, const std::string& k) {
  r.Add(k + "tick_hz", &p.tick_hz, 1, 1000, "physics and control rate (Hz)");
  r.Add(k + "robot.length_m", &p.robot.length_m, 0.1, 10, "footprint length");
  r.Add(k + "robot.width_m", &p.robot.width_m, 0.1, 10, "footprint width");
  r.Add(k + "robot.max_speed_mps", &p.robot.max_speed_mps, 0.01, 20, "speed limit");
  r.Add(k + "robot.max_accel_mps2", &p.robot.max_accel_mps2, 0.01, 50, "acceleration limit");
  r.Add(k + "robot.max_turn_rate_rps", &p.robot.max_turn_rate_rps, 0.01, 20, "turn-rate limit");
  r.Add(k + "robot.max_turn_accel_rps2", &p.robot.max_turn_accel_rps2, 0.01, 100, "turn acceleration limit");
  r.Add(k + "robot.slip_per_roughness", &p.robot.slip_per_roughness, 0, 100, "slip fraction per metre of RMS roughness");
  r.Add(k + "robot.slip_per_slope", &p.robot.slip_per_slope, 0, 100, "slip fraction per radian of slope");
  r.Add(k + "robot.max_slip", &p.robot.max_slip, 0, 0.99, "largest slip fraction");
  r.Add(k + "lidar.range_m", &p.lidar.range_m, 0.5, 200, "LiDAR range");
  r.Add(k + "lidar.beams", &p.lidar.beams, 8, 4096, "beams over 360 degrees");
  r.Add(k + "lidar.rate_hz", &p.lidar.rate_hz, 0.1, 100, "scan rate; must divide tick_hz");
  r.Add(k + "lidar.range_noise_m", &p.lidar.range_noise_m, 0, 5, "range noise standard deviation");
  r.Add(k + "lidar.fence_detect_range_m", &p.lidar.fence_detect_range_m, 0, 200, "fences return points only this close (0: never)");
  r.Add(k + "terrain_sensor.range_m", &p.terrain_sensor.range_m, 0.5, 100, "terrain sensing range");
  r.Add(k + "terrain_sensor.rate_hz", &p.terrain_sensor.rate_hz, 0.01, 100, "terrain sensing rate; must divide lidar.rate_hz");
  r.Add(k + "terrain_sensor.slope_noise_rad", &p.terrain_sensor.slope_noise_rad, 0, 2, "slope noise at range 0");
  r.Add(k + "terrain_sensor.step_noise_m", &p.terrain_sensor.step_noise_m, 0, 5, "step noise at range 0");
  r.Add(k + "terrain_sensor.roughness_noise_m", &p.terrain_sensor.roughness_noise_m, 0, 5, "roughness noise at range 0");
  r.Add(k + "terrain_sensor.noise_range_ref_m", &p.terrain_sensor.noise_range_ref_m, 0.01, 100, "noise grows by its base per this range");
  r.Add(k + "terrain_sensor.cvar_alpha", &p.terrain_sensor.cvar_alpha, 0.01, 0.999, "CVaR level of the perceived risk");
  r.Add(k + "terrain_sensor.risk.slope_crit_rad", &p.terrain_sensor.risk.slope_crit_rad, 0.01, 1.5, "slope at risk 1");
  r.Add(k + "terrain_sensor.risk.step_crit_m", &p.terrain_sensor.risk.step_crit_m, 0.01, 10, "step at risk 1");
  r.Add(k + "terrain_sensor.risk.roughness_crit_m", &p.terrain_sensor.risk.roughness_crit_m, 0.01, 10, "roughness at risk 1");
  r.Add(k + "odometry.speed_noise_frac", &p.odometry.speed_noise_frac, 0, 1, "multiplicative wheel-speed noise");
  r.Add(k + "odometry.turn_noise_rps", &p.odometry.turn_noise_rps, 0, 1, "additive turn-rate noise");
  r.Add(k + "localization.correction_time_s", &p.localization.correction_time_s, 0.01, 1000, "time constant pulling the estimate to the truth");
  r.Add(k + "localization.position_noise_m", &p.localization.position_noise_m, 0, 1, "position noise per tick");
  r.Add(k + "localization.heading_noise_rad", &p.localization.heading_noise_rad, 0, 1, "heading noise per tick");
  r.Add(k + "coverage.radius_m", &p.coverage.radius_m, 0.1, 50, "coverage radius (the paper's metric)");
  r.Add(k + "coverage.resolution_m", &p.coverage.resolution_m, 0.05, 2, "coverage grid cell");
  r.Add(k + "clearance_cap_m", &p.clearance_cap_m, 0.1, 50, "clearances are reported up to this distance");
}

void SimParams::Validate() const {
  RequirePositive("tick_hz", tick_hz);
  RequirePositive("robot.length_m", robot.length_m);
  RequirePositive("robot.width_m", robot.width_m);
  RequirePositive("robot.max_speed_mps", robot.max_speed_mps);
  RequirePositive("robot.max_accel_mps2", robot.max_accel_mps2);
  RequirePositive("robot.max_turn_rate_rps", robot.max_turn_rate_rps);
  RequirePositive("robot.max_turn_accel_rps2", robot.max_turn_accel_rps2);
  RequireNonNegative("robot.slip_per_roughness", robot.slip_per_roughness);
  RequireNonNegative("robot.slip_per_slope", robot.slip_per_slope);
  if (!(robot.max_slip >= 0.0 && robot.max_slip < 1.0))
    throw InputError("params", "robot.max_slip", Text(robot.max_slip), "must be in [0, 1)");
  RequirePositive("lidar.range_m", lidar.range_m);
  if (lidar.beams < 8 || lidar.beams > 4096)
    throw InputError("params", "lidar.beams", std::to_string(lidar.beams), "must be in [8, 4096]");
  RequirePositive("lidar.rate_hz", lidar.rate_hz);
  RequireNonNegative("lidar.range_noise_m", lidar.range_noise_m);
  RequireNonNegative("lidar.fence_detect_range_m", lidar.fence_detect_range_m);
  RequirePositive("terrain_sensor.range_m", terrain_sensor.range_m);
  RequirePositive("terrain_sensor.rate_hz", terrain_sensor.rate_hz);
  RequireNonNegative("terrain_sensor.slope_noise_rad", terrain_sensor.slope_noise_rad);
  RequireNonNegative("terrain_sensor.step_noise_m", terrain_sensor.step_noise_m);
  RequireNonNegative("terrain_sensor.roughness_noise_m", terrain_sensor.roughness_noise_m);
  RequirePositive("terrain_sensor.noise_range_ref_m", terrain_sensor.noise_range_ref_m);
  if (!(terrain_sensor.cvar_alpha > 0.0 && terrain_sensor.cvar_alpha < 1.0))
    throw InputError("params", "terrain_sensor.cvar_alpha", Text(terrain_sensor.cvar_alpha), "must be in (0, 1)");
  RequirePositive("terrain_sensor.risk.slope_crit_rad", terrain_sensor.risk.slope_crit_rad);
  RequirePositive("terrain_sensor.risk.step_crit_m", terrain_sensor.risk.step_crit_m);
  RequirePositive("terrain_sensor.risk.roughness_crit_m", terrain_sensor.risk.roughness_crit_m);
  RequireNonNegative("odometry.speed_noise_frac", odometry.speed_noise_frac);
  RequireNonNegative("odometry.turn_noise_rps", odometry.turn_noise_rps);
  RequirePositive("localization.correction_time_s", localization.correction_time_s);
  RequireNonNegative("localization.position_noise_m", localization.position_noise_m);
  RequireNonNegative("localization.heading_noise_rad", localization.heading_noise_rad);
  RequirePositive("coverage.radius_m", coverage.radius_m);
  if (!(coverage.resolution_m >= 0.05 && coverage.resolution_m <= 2.0))
    throw InputError("params", "coverage.resolution_m", Text(coverage.resolution_m), "must be in [0.05, 2]");
  RequirePositive("clearance_cap_m", clearance_cap_m);
  (void)TicksPerScan();
  (void)ScansPerTerrainUpdate();
}

}  // namespace mldm::sim
