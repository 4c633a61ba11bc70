#include "search/robot_system.h"

namespace mldm::search {

void RegisterDisturbanceParams(sim::ConfigRegistry& r, DisturbanceParams& p, const std::string& k) {
  r.Add(k + "terrain_bias_sigma", &p.terrain_bias_sigma, 0.0, 10.0,
        "per-step bias of every terrain risk-feature measurement, in units of that measurement's noise");
  r.Add(k + "hidden_hazard_p", &p.hidden_hazard_p, 0.0, 0.5, "per-step probability that lethal terrain near the robot becomes under-reported");
  r.Add(k + "hidden_radius_m", &p.hidden_radius_m, 0.0, 50.0, "a hidden hazard covers the lethal cells this near the robot");
  r.Add(k + "hidden_underreport", &p.hidden_underreport, 0.0, 1.0, "a hidden hazard's measured features are scaled by 1 - this");
  r.Add(k + "odometry_speed_sigma", &p.odometry_speed_sigma, 0.0, 1.0, "per-step multiplicative error of the measured speed");
  r.Add(k + "odometry_turn_sigma", &p.odometry_turn_sigma, 0.0, 1.0, "per-step bias of the measured turn rate (rad/s)");
  r.Add(k + "pose_jump_p", &p.pose_jump_p, 0.0, 0.5, "per-step probability that the pose estimate jumps");
  r.Add(k + "pose_jump_sigma_m", &p.pose_jump_sigma_m, 0.0, 20.0, "standard deviation of a pose jump in x and in y (m)");
  r.Add(k + "pose_jump_sigma_rad", &p.pose_jump_sigma_rad, 0.0, 3.14, "standard deviation of a pose jump in heading (rad)");
  r.Add(k + "graph_drop_p", &p.graph_drop_p, 0.0, 0.5, "per-step probability that one node or edge added to the global IRM is dropped for good");
  r.Add(k + "graph_delay_p", &p.graph_delay_p, 0.0, 0.5, "per-step probability that the global IRM's updates are held back");
  r.Add(k + "graph_delay_s", &p.graph_delay_s, 0.0, 600.0, "how long held-back graph updates wait (s)");
  r.Add(k + "graph_spurious_p", &p.graph_spurious_p, 0.0, 0.5, "per-step probability that a spurious frontier appears in the global IRM");
  r.Add(k + "spurious_range_m", &p.spurious_range_m, 0.0, 100.0, "a spurious frontier lies 4 m + |N(0, this^2)| from the robot");
  r.Add(k + "spurious_gain_m2", &p.spurious_gain_m2, 0.0, 10000.0, "the coverage gain a spurious frontier promises (m2)");
  r.Add(k + "spurious_life_s", &p.spurious_life_s, 0.0, 3600.0, "a spurious frontier stays this long unless reached (s)");
}

void RegisterStressParams(sim::ConfigRegistry& r, StressParams& p, const std::string& k) {
  r.Add(k + "step_s", &p.step_s, 0.05, 60.0, "simulated time per AST step (s)");
  r.Add(k + "horizon_s", &p.horizon_s, 1.0, 86400.0, "an episode without a failure ends after this long (s)");
  r.Add(k + "stuck_window_s", &p.stuck_window_s, 1.0, 3600.0, "stuck: no new coverage for this long while frontiers remain (s)");
  r.Add(k + "oscillation_switches", &p.oscillation_switches, 1, 100000, "stuck (oscillation): more policy switches than this within the window");
  r.Add(k + "oscillation_window_s", &p.oscillation_window_s, 1.0, 3600.0, "the window in which policy switches are counted (s)");
  r.Add(k + "clearance_scale_m", &p.clearance_scale_m, 0.01, 100.0, "the clearance that counts as distance 1 in the distance to failure (m)");
}

}  // namespace mldm::search
