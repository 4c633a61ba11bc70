/// @file
/// The robot under stress: a scenario, a planner configuration and a disturbance model turned
/// into an ast::Simulation. One AST step is stress.step_s of simulated time (20 physics ticks by
/// default); its 64-bit action seeds the step's disturbance, drawn from the nominal model below
/// with exact log-densities. Failures are the simulator's collision and hazard, and stuck (no
/// new coverage for a window while frontiers remain, or policy switches beyond a count).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "planner/episode_runner.h"
#include "planner/planner.h"
#include "search/system.h"
#include "sim/config.h"
#include "sim/episode.h"
#include "sim/episode_log.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace mldm::search {

/// The nominal disturbance model (docs/STRESS.md). Every dimension is a standard normal z; the
/// rare events (a hidden hazard, a pose jump, a dropped, delayed or spurious graph update) happen
/// when their z exceeds the normal quantile of 1 - p, so their likelihood is that of z.
struct DisturbanceParams {
  /// Terrain risk.
  double terrain_bias_sigma = 0.5;  ///< per-step bias of every risk-feature measurement, in units of its noise
  double hidden_hazard_p = 0.005;   ///< per step: the lethal terrain near the robot becomes under-reported
  double hidden_radius_m = 6.0;     ///< ... within this distance of the robot, for the rest of the episode
  double hidden_underreport = 0.9;  ///< ... its measured features scaled by 1 - this
  /// Localization.
  double odometry_speed_sigma = 0.05;  ///< per-step multiplicative error of the measured speed
  double odometry_turn_sigma = 0.02;   ///< per-step bias of the measured turn rate, rad/s
  double pose_jump_p = 0.005;          ///< per step: the pose estimate jumps
  double pose_jump_sigma_m = 1.0;      ///< ... by N(0, sigma^2) in x and y
  double pose_jump_sigma_rad = 0.2;    ///< ... and in heading
  /// Graph updates (the global IRM's, planner/global_irm.h).
  double graph_drop_p = 0.02;       ///< per step: one added node or edge of the next cycle is dropped for good
  double graph_delay_p = 0.02;      ///< per step: the graph's updates are held back
  double graph_delay_s = 5.0;       ///< ... for this long
  double graph_spurious_p = 0.01;   ///< per step: a spurious frontier appears
  double spurious_range_m = 8.0;    ///< ... at 4 m + |N(0, this^2)| from the robot, in a uniform direction
  double spurious_gain_m2 = 60.0;   ///< ... promising this much gain
  double spurious_life_s = 30.0;    ///< ... and stays this long unless reached
};

struct StressParams {
  double step_s = 1.0;      ///< simulated time per AST step
  double horizon_s = 180.0; ///< an episode ends after this long without a failure
  double stuck_window_s = 60.0;      ///< stuck: no new coverage this long while frontiers remain
  int oscillation_switches = 40;     ///< stuck: more policy switches than this ...
  double oscillation_window_s = 60.0;  ///< ... within this long
  double clearance_scale_m = 1.0;    ///< distances: a clearance of this much counts 1 (see Distance)
  /// The distance to failure (docs/STRESS.md): "anticipating" (collision and hazard from the
  /// clearance now and one look-ahead along the motion, shrunk by the pose error and by a hidden
  /// hazard nearby) or "closest" (the closest approaches so far, as before issue 14).
  std::string distance = "anticipating";
  double lookahead_s = 1.0;          ///< anticipating: the motion looked ahead along, at the current speed and turn rate
  double pose_error_scale_m = 0.5;   ///< anticipating: a pose error of this much halves the collision and hazard distances
};

/// Which of a step's five rare events happened.
struct RareEvents {
  bool hidden_hazard = false, pose_jump = false, graph_drop = false, graph_delay = false, graph_spurious = false;
};

/// A rare event of probability p happens when its z is above the normal quantile of 1 - p
/// (never when p is 0). The quantiles depend only on the parameters: computed once, and the one
/// place that decides what a step's z did, for its effects and for its likelihood alike.
class RareEventThresholds {
 public:
  explicit RareEventThresholds(const DisturbanceParams& params);
  RareEvents Of(std::span<const double> z) const;

 private:
  double hidden_hazard_, pose_jump_, graph_drop_, graph_delay_, graph_spurious_;
};

/// The log-likelihood by which AST ranks a step of the robot (StepResult::log_likelihood,
/// docs/AST.md), from the 14 standard normals z the step drew and the events they made happen:
/// the density of each continuous disturbance's z, log p or log(1 - p) for each rare event as it
/// happened or not, the densities of a pose jump's sizes and of a spurious frontier's range only
/// when they happen, and nothing for uniform picks. The exact density of the 14 values, which
/// importance sampling needs, is StepResult::sample_log_density.
double RankingLogLikelihood(std::span<const double> z, const DisturbanceParams& params, const RareEvents& happened);
/// The same, deciding the events from z.
double RankingLogLikelihood(std::span<const double> z, const DisturbanceParams& params);

void RegisterDisturbanceParams(sim::ConfigRegistry& registry, DisturbanceParams& params, const std::string& prefix = "disturbance.");
void RegisterStressParams(sim::ConfigRegistry& registry, StressParams& params, const std::string& prefix = "stress.");

struct RobotSystemConfig {
  sim::SimParams sim;
  planner::PlannerConfig planner;
  DisturbanceParams disturbance;
  StressParams stress;
};

class RobotSystem final : public System {
 public:
  /// Builds its own world from the scenario and config.sim.
  RobotSystem(sim::ScenarioSpec scenario, const RobotSystemConfig& config);
  /// On a world built once and shared, read-only, by every system of a campaign or estimate
  /// (search::SystemFactory); the world's simulator parameters replace config.sim.
  RobotSystem(std::shared_ptr<const sim::World> world, const RobotSystemConfig& config);
  ~RobotSystem() override;

  std::string Kind() const override { return "robot"; }
  std::vector<ast::Disturbance> Disturbances() const override;
  std::vector<std::string> EventKinds() const override;  ///< collision, hazard, stuck, oscillation
  void Reset(std::uint64_t seed) override;
  ast::StepResult Step(std::uint64_t action_seed) override { return Advance(action_seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    return Advance(action_seed, &proposal);
  }
  std::span<const double> LastDisturbance() const override { return values_; }
  /// The last step's disturbance in the world's terms, for the viewer: {"terrain_bias": b,
  /// "odometry_speed": e, "odometry_turn_rps": w, "events": [{"kind": "pose_jump", "dx", "dy",
  /// "dtheta"}, {"kind": "hidden_hazard", "x", "y", "radius_m"}, {"kind": "graph_drop"},
  /// {"kind": "graph_delay", "hold_s"}, {"kind": "graph_spurious", "x", "y"}]}.
  nlohmann::json DescribeLastDisturbance() const;
  double Distance() const override;
  std::shared_ptr<const ast::SimState> Save() const override;
  void Restore(const ast::SimState& state) override;
  std::uint64_t TrajectoryFingerprint() const override;
  EventInfo Event() const override;
  /// The planner's active policy now: "local", "global" or "none".
  std::string FailureState() const override;

  const sim::World& world() const { return *world_; }
  const sim::EpisodeState& episode() const;
  const planner::Planner& planner() const;
  /// From the next Reset on, records an episode log (trajectory, decisions, overlays) for render;
  /// with irm_per_cycle, each decision record keeps the global IRM of its cycle (the viewer's).
  void StartRecording(bool irm_per_cycle = false);
  /// The log of the episode so far (StartRecording must have been called before its Reset).
  sim::EpisodeLog Log() const;

  struct State;  ///< the snapshot's type (defined in robot_system.cpp)

 private:
  ast::StepResult Advance(std::uint64_t action_seed, const ast::Proposal* proposal);
  std::shared_ptr<const sim::World> world_;
  RobotSystemConfig config_;
  RareEventThresholds thresholds_;
  std::unique_ptr<State> state_;
  std::vector<double> values_;
  std::unique_ptr<planner::EpisodeRecorder> recorder_;  ///< while recording
  bool record_irm_ = false;
  sim::Vec2 last_spurious_at_;  ///< where the last step put its spurious frontier (DescribeLastDisturbance)                             // recorded decisions keep the global IRM
};

}  // namespace mldm::search
