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
