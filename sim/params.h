/// @file
/// Parameters of the simulated robot and its sensors, with the documented defaults
/// (docs/SIMULATOR.md). Plain structs: a default-constructed SimParams is the reference robot.
#pragma once

#include "sim/config.h"
#include "sim/terrain.h"

namespace mldm::sim {

struct RobotParams {
  double length_m = 1.0;  ///< footprint, a Husky-class ground robot
  double width_m = 0.7;
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 1.0;
  double max_turn_rate_rps = 1.5;
  double max_turn_accel_rps2 = 4.0;
  /// Slip fraction s = min(max_slip, slip_per_roughness * roughness + slip_per_slope * slope).
  double slip_per_roughness = 3.0;  ///< per metre of RMS roughness
  double slip_per_slope = 0.8;      ///< per radian of slope
  double max_slip = 0.6;
};

struct LidarParams {
  double range_m = 20.0;
  int beams = 360;
  double rate_hz = 5.0;
  double range_noise_m = 0.02;  ///< standard deviation of each return
  /// Fences are seen through, except this close: a mesh fence returns points only at short
  /// range (0: never). Coverage and terrain sensing still see through them at any range.
  double fence_detect_range_m = 1.5;
};

struct TerrainSensorParams {
  double range_m = 6.0;
  double rate_hz = 2.5;
  /// Feature noise standard deviation at range r: base * (1 + r / noise_range_ref_m).
  double slope_noise_rad = 0.04;
  double step_noise_m = 0.04;
  double roughness_noise_m = 0.015;
  double noise_range_ref_m = 2.0;
  double cvar_alpha = 0.9;  ///< perceived risk = CVaR_alpha of the risk under the belief
  RiskModel risk;
  bool operator==(const TerrainSensorParams&) const = default;
};

struct OdometryParams {
  double speed_noise_frac = 0.02;  ///< multiplicative noise on measured wheel speed
  double turn_noise_rps = 0.01;    ///< additive noise on measured turn rate
};

/// The pose estimate is dead reckoning from odometry corrected toward the truth with time
/// constant correction_time_s (standing in for LiDAR scan matching), plus white noise.
struct LocalizationParams {
  double correction_time_s = 2.0;
  double position_noise_m = 0.003;    ///< per tick
  double heading_noise_rad = 0.0005;  ///< per tick
};

struct CoverageParams {
  double radius_m = 4.0;
  double resolution_m = 0.25;
};

struct SimParams {
  double tick_hz = 20.0;  ///< physics and control integration rate
  RobotParams robot;
  LidarParams lidar;
  TerrainSensorParams terrain_sensor;
  OdometryParams odometry;
  LocalizationParams localization;
  CoverageParams coverage;
  double clearance_cap_m = 2.0;  ///< clearances are reported up to this distance

  double dt_s() const { return 1.0 / tick_hz; }
  int TicksPerScan() const;          ///< tick_hz / lidar.rate_hz
  int ScansPerTerrainUpdate() const;  ///< lidar.rate_hz / terrain_sensor.rate_hz
  /// Throws InputError (file "params") naming the first invalid field.
  void Validate() const;
};

/// Binds every simulator parameter to the key `prefix + name` (e.g. "sim.lidar.range_m").
void RegisterSimParams(ConfigRegistry& registry, SimParams& params, const std::string& prefix = "sim.");

}  // namespace mldm::sim
