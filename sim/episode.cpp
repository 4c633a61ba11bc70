#include "sim/episode.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace mldm::sim {

const char* EventName(EventKind k) {
  switch (k) {
    case EventKind::kCollision: return "collision";
    case EventKind::kHazard: return "hazard";
  }
  return "unknown";
}

namespace {

constexpr double kContactRelease_m = 0.05;

double Approach(double current, double target, double max_delta) {
  return current + std::clamp(target - current, -max_delta, max_delta);
}

void TakeScan(const World& world, EpisodeState& s, bool observe_terrain) {
  const auto& lp = world.params().lidar;
  thread_local std::vector<float> truth;
  truth.resize(static_cast<std::size_t>(lp.beams));
  world.Scan(s.robot.pose, lp.range_m, truth);
  s.coverage.Update(s.robot.pose, truth, world.params().coverage.radius_m);
  if (observe_terrain)
    s.terrain_belief.Observe(world, s.robot.pose, truth, s.rng.terrain, s.disturbance.Any() ? &s.disturbance : nullptr);
  s.scan.resize(truth.size());
  // Fences return points only at close range (coverage and terrain above saw through them).
  const bool fences = world.has_fences() && lp.fence_detect_range_m > 0.0 &&
                      world.beam_directions().size() == truth.size();
  const double c = std::cos(s.robot.pose.theta), sn = std::sin(s.robot.pose.theta);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    double range = truth[i];
    if (fences) {
      const double near = std::min(static_cast<double>(truth[i]), lp.fence_detect_range_m);
      const double fence = world.CastRayFences(s.robot.pose.position(), Rotate(world.beam_directions()[i], c, sn), near);
      if (fence < near) range = fence;
    }
    // A beam with no return reports exactly the maximum range, as a LiDAR reports "no return";
    // noise applies to returns only (and never pushes one out to the no-return value).
    const double noise = lp.range_noise_m * s.rng.lidar.Normal();
    s.scan[i] = range >= lp.range_m ? static_cast<float>(lp.range_m)
                                    : static_cast<float>(std::clamp(range + noise, 0.0, lp.range_m * (1.0 - 1e-6)));
  }
  s.scan_tick = s.tick;
}

void UpdateClearances(const World& world, EpisodeState& s) {
  const double cap = world.params().clearance_cap_m;
  s.obstacle_clearance_m = world.FootprintClearance(world.Footprint(s.robot.pose), cap);
  s.lethal_clearance_m = world.terrain().DistanceToLethal(s.robot.pose.position(), cap);
  s.min_obstacle_clearance_m = std::min(s.min_obstacle_clearance_m, s.obstacle_clearance_m);
  s.min_lethal_clearance_m = std::min(s.min_lethal_clearance_m, s.lethal_clearance_m);
}

}  // namespace

EpisodeState Reset(const World& world, std::uint64_t seed) {
  EpisodeState s;
  s.seed = seed;
  s.rng = EpisodeRngs(seed);
  s.robot.pose = world.scenario().start;
  s.estimated_pose = s.robot.pose;
  s.coverage = CoverageMap(world.coverage_grid());
  s.terrain_belief = TerrainBelief(world.terrain().grid(), world.params().terrain_sensor);
  s.min_obstacle_clearance_m = world.params().clearance_cap_m;
  s.min_lethal_clearance_m = world.params().clearance_cap_m;
  UpdateClearances(world, s);
  TakeScan(world, s, true);
  return s;
}

StepResult Step(const World& world, EpisodeState& s, const VelocityCommand& cmd) {
  const SimParams& p = world.params();
  const RobotParams& rp = p.robot;
  const double dt = p.dt_s();
  StepResult result;
  const std::size_t events_before = s.events.size();

  if (s.alive) {
    // Command limits: speed, turn rate, and the accelerations the motors can deliver.
    const double v_target = std::clamp(std::isfinite(cmd.v_mps) ? cmd.v_mps : 0.0, -rp.max_speed_mps, rp.max_speed_mps);
    const double w_target =
        std::clamp(std::isfinite(cmd.omega_rps) ? cmd.omega_rps : 0.0, -rp.max_turn_rate_rps, rp.max_turn_rate_rps);
    s.robot.v_mps = Approach(s.robot.v_mps, v_target, rp.max_accel_mps2 * dt);
    s.robot.omega_rps = Approach(s.robot.omega_rps, w_target, rp.max_turn_accel_rps2 * dt);

    // Slip: the ground velocity lags and wanders from the wheel velocity on rough or
    // sloped ground (docs/SIMULATOR.md gives the model).
    const TerrainFeatures& ground = world.terrain().FeaturesAt(s.robot.pose.position());
    const double slip = std::min(rp.max_slip, rp.slip_per_roughness * ground.roughness_m + rp.slip_per_slope * ground.slope_rad);
    double v_ground = s.robot.v_mps, w_ground = s.robot.omega_rps, v_lateral = 0.0;
    if (slip > 0.0 && (s.robot.v_mps != 0.0 || s.robot.omega_rps != 0.0)) {
      v_ground *= 1.0 - slip * s.rng.slip.Uniform();
      w_ground += slip * (0.5 * s.robot.omega_rps + 0.3 * std::fabs(s.robot.v_mps)) * s.rng.slip.Normal();
      v_lateral = 0.3 * slip * s.robot.v_mps * s.rng.slip.Normal();
    }

    const Pose2 before = s.robot.pose;
    const double mid = before.theta + 0.5 * w_ground * dt;
    const double c = std::cos(mid), sn = std::sin(mid);
    Pose2 after{before.x + (v_ground * c - v_lateral * sn) * dt, before.y + (v_ground * sn + v_lateral * c) * dt,
                WrapAngle(before.theta + w_ground * dt)};

    const double cap = p.clearance_cap_m;
    const double clearance = world.FootprintClearance(world.Footprint(after), cap);
    if (clearance <= 0.0) {
      // Contact: the robot is stopped where it was; the event marks the first touch.
      if (!s.in_contact) s.events.push_back({EventKind::kCollision, static_cast<double>(s.tick + 1) * dt, after.position()});
      s.in_contact = true;
      s.robot.v_mps = 0.0;
      s.robot.omega_rps = 0.0;
      v_ground = w_ground = 0.0;
      s.obstacle_clearance_m = 0.0;
      s.min_obstacle_clearance_m = 0.0;
      s.lethal_clearance_m = world.terrain().DistanceToLethal(before.position(), cap);
      s.min_lethal_clearance_m = std::min(s.min_lethal_clearance_m, s.lethal_clearance_m);
    } else {
      // Contact ends only once the robot is clearly free again, so that creeping along or
      // pushing against a wall counts as one collision.
      if (clearance > kContactRelease_m) s.in_contact = false;
      s.distance_m += Norm(after.position() - before.position());
      s.robot.pose = after;
      s.obstacle_clearance_m = clearance;
      s.min_obstacle_clearance_m = std::min(s.min_obstacle_clearance_m, clearance);
      s.lethal_clearance_m = world.terrain().DistanceToLethal(after.position(), cap);
      s.min_lethal_clearance_m = std::min(s.min_lethal_clearance_m, s.lethal_clearance_m);
      if (world.terrain().IsLethal(after.position())) {
        s.events.push_back({EventKind::kHazard, static_cast<double>(s.tick + 1) * dt, after.position()});
        s.alive = false;
        s.robot.v_mps = s.robot.omega_rps = 0.0;
        s.lethal_clearance_m = s.min_lethal_clearance_m = 0.0;
      }
    }

    // Odometry measures the wheels, not the ground: slip is invisible to it.
    const OdometryParams& op = p.odometry;
    s.odometry.v_mps = s.robot.v_mps * (1.0 + op.speed_noise_frac * s.rng.odometry.Normal());
    s.odometry.omega_rps = s.robot.omega_rps + op.turn_noise_rps * s.rng.odometry.Normal();
    if (s.disturbance.odometry_speed_error != 0.0 || s.disturbance.odometry_turn_bias_rps != 0.0) {
      s.odometry.v_mps *= 1.0 + s.disturbance.odometry_speed_error;
      s.odometry.omega_rps += s.disturbance.odometry_turn_bias_rps;
    }
  } else {
    s.odometry = {};
  }

  // Localization: dead reckoning from odometry, pulled toward the truth with time constant
  // tau (scan matching), so slip shows up as a pose error that decays over seconds.
  {
    const LocalizationParams& lp = p.localization;
    Pose2& e = s.estimated_pose;
    const double mid = e.theta + 0.5 * s.odometry.omega_rps * dt;
    Pose2 dead{e.x + s.odometry.v_mps * std::cos(mid) * dt, e.y + s.odometry.v_mps * std::sin(mid) * dt,
               e.theta + s.odometry.omega_rps * dt};
    const double keep = std::exp(-dt / lp.correction_time_s);
    const Pose2& t = s.robot.pose;
    e.x = t.x + (dead.x - t.x) * keep + lp.position_noise_m * s.rng.localization.Normal();
    e.y = t.y + (dead.y - t.y) * keep + lp.position_noise_m * s.rng.localization.Normal();
    e.theta = WrapAngle(t.theta + WrapAngle(dead.theta - t.theta) * keep + lp.heading_noise_rad * s.rng.localization.Normal());
  }

  ++s.tick;
  const int ticks_per_scan = p.TicksPerScan();
  if (s.tick % ticks_per_scan == 0) {
    const std::int64_t scan_index = s.tick / ticks_per_scan;
    TakeScan(world, s, scan_index % p.ScansPerTerrainUpdate() == 0);
    result.scanned = true;
  }
  result.new_events = static_cast<int>(s.events.size() - events_before);
  return result;
}

namespace {
struct Hasher {
  std::uint64_t h = 0x6A09E667F3BCC909ull;
  void Add(std::uint64_t v) { h = Mix64(h ^ v); }
  void Add(double v) { Add(std::bit_cast<std::uint64_t>(v)); }
  void Add(std::int64_t v) { Add(static_cast<std::uint64_t>(v)); }
  void Add(const Pose2& p) { Add(p.x); Add(p.y); Add(p.theta); }
};
}  // namespace

std::uint64_t Fingerprint(const EpisodeState& s) {
  Hasher h;
  h.Add(s.seed);
  h.Add(s.tick);
  h.Add(s.robot.pose);
  h.Add(s.robot.v_mps);
  h.Add(s.robot.omega_rps);
  h.Add(s.estimated_pose);
  h.Add(static_cast<std::uint64_t>(s.coverage.covered_cells()));
  h.Add(s.distance_m);
  h.Add(s.obstacle_clearance_m);
  h.Add(s.lethal_clearance_m);
  for (float r : s.scan) h.Add(static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(r)));
  for (const Event& e : s.events) {
    h.Add(static_cast<std::uint64_t>(e.kind));
    h.Add(e.time_s);
    h.Add(e.where.x);
    h.Add(e.where.y);
  }
  for (const Rng* r : {&s.rng.lidar, &s.rng.odometry, &s.rng.slip, &s.rng.terrain, &s.rng.localization}) {
    Rng copy = *r;
    h.Add(copy.NextU64());
  }
  return h.h;
}

}  // namespace mldm::sim
