/// @file
/// The mutable half of a simulation: EpisodeState is a copyable value holding everything that
/// changes in an episode (a copy is a snapshot), and Step advances it by one physics tick.
/// Same world, seed and commands give the same trajectory, bit for bit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/coverage.h"
#include "sim/rng.h"
#include "sim/terrain_belief.h"
#include "sim/world.h"

namespace mldm::sim {

enum class EventKind { kCollision, kHazard };
const char* EventName(EventKind k);

struct Event {
  EventKind kind;
  double time_s = 0.0;
  Vec2 where;
  bool operator==(const Event&) const = default;
};

struct VelocityCommand {
  double v_mps = 0.0;
  double omega_rps = 0.0;
};

/// The robot's true state: pose and wheel velocities (what the motors do; the ground
/// velocity differs from them by slip).
struct RobotState {
  Pose2 pose;
  double v_mps = 0.0;
  double omega_rps = 0.0;
  bool operator==(const RobotState&) const = default;
};

struct OdometryReading {
  double v_mps = 0.0;
  double omega_rps = 0.0;
};

/// Named RNG streams, each split from the episode seed (sim/rng.h).
struct EpisodeRngs {
  Rng lidar, odometry, slip, terrain, localization;
  explicit EpisodeRngs(std::uint64_t seed = 0)
      : lidar(seed, "lidar"), odometry(seed, "odometry"), slip(seed, "slip"), terrain(seed, "terrain"),
        localization(seed, "localization") {}
  bool operator==(const EpisodeRngs&) const = default;
};

/// Disturbances of the robot's sensing, set by a stress tester (search/robot_system.h) and
/// zero in a nominal episode, where they change nothing. Part of the state, so snapshots keep them.
struct SensorDisturbance {
  double terrain_bias = 0.0;           ///< added to every risk-feature measurement, in units of its noise
  double odometry_speed_error = 0.0;   ///< measured speed scaled by 1 + this
  double odometry_turn_bias_rps = 0.0; ///< added to the measured turn rate
  /// Hidden hazards: lethal terrain the terrain sensor under-reports, its measured features
  /// scaled by 1 - underreport, inside each circle.
  struct Hidden {
    Vec2 center;
    double radius_m = 0.0;
    double underreport = 0.0;
    bool operator==(const Hidden&) const = default;
  };
  std::vector<Hidden> hidden;
  bool Any() const { return terrain_bias != 0.0 || odometry_speed_error != 0.0 || odometry_turn_bias_rps != 0.0 || !hidden.empty(); }
  bool operator==(const SensorDisturbance&) const = default;
};

struct EpisodeState {
  std::uint64_t seed = 0;
  std::int64_t tick = 0;
  RobotState robot;
  Pose2 estimated_pose;
  OdometryReading odometry;
  /// Latest LiDAR scan as measured (noisy), beam i at heading + World::BeamAngle(i, n); a beam
  /// with no return within range reads exactly lidar.range_m.
  std::vector<float> scan;
  std::int64_t scan_tick = -1;
  CoverageMap coverage;
  TerrainBelief terrain_belief;
  EpisodeRngs rng;
  double distance_m = 0.0;
  double obstacle_clearance_m = 0.0;  ///< footprint to the nearest motion-blocking geometry
  double lethal_clearance_m = 0.0;    ///< robot centre to the nearest lethal cell
  double min_obstacle_clearance_m = 0.0;
  double min_lethal_clearance_m = 0.0;
  bool in_contact = false;
  bool alive = true;  ///< false once the robot has entered lethal terrain
  std::vector<Event> events;
  SensorDisturbance disturbance;

  double time_s(const World& w) const { return static_cast<double>(tick) * w.params().dt_s(); }
};

/// A fresh episode at the scenario's start pose with the first scan taken.
EpisodeState Reset(const World& world, std::uint64_t seed);

struct StepResult {
  bool scanned = false;  ///< a new scan is in state.scan
  int new_events = 0;    ///< events appended this tick
};

/// One physics tick: command limits, slip, motion, contact, hazard, odometry, localization,
/// and the sensors due at this tick.
StepResult Step(const World& world, EpisodeState& state, const VelocityCommand& cmd);

/// 64-bit hash of everything in the state that is part of the trajectory (poses, velocities,
/// clearances, coverage count, events, RNG states): two states with equal fingerprints have
/// followed the same trajectory to this point, barring a hash collision.
std::uint64_t Fingerprint(const EpisodeState& state);

}  // namespace mldm::sim
