// The system under test: the hierarchical coverage planner with risk-aware meta-level decision
// making (the paper, Sections III and IV), and its baselines HCP, NBV and HFE behind the same
// interface. Each planning cycle it updates the IRMs, solves the coverage policies, turns the
// chosen one into x_A* (A*) and x_kino (kinodynamic planner), and between cycles tracks x_A*
// with the kinodynamic planner. It sees only the robot's sensing, never the ground truth.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "planner/astar.h"
#include "planner/controller.h"
#include "planner/frontier.h"
#include "planner/global_irm.h"
#include "planner/graph_disturbance.h"
#include "planner/kinodynamic.h"
#include "planner/local_policy.h"
#include "planner/mldm.h"
#include "planner/robot_map.h"
#include "sim/config.h"
#include "sim/rng.h"

namespace mldm::planner {

struct GlobalPolicyParams {
  double discount = 0.95;       // gamma_g, per step_m of path (Eq. 2)
  double step_m = 2.0;
  double risk_weight = 2.0;     // graph search cost: length + risk_weight * risk
  double min_distance_m = 0.0;  // frontiers nearer than this are left to the local policy (0: none)
};


struct HcpParams {
  double reach_m = 3.0;  // a chosen global frontier is kept until the robot is this near
};

struct NbvParams {
  int samples = 24;
  double radius_m = 10.0;
  double cost_lambda = 0.15;  // score = gain * exp(-lambda * path cost)
  double reach_m = 1.5;
  double min_gain_m2 = 2.0;
  std::string gain = "map";  // "map": unmapped area in view (Bircher et al.), or "coverage": uncovered
};

struct HfeParams {
  double reach_m = 2.0;
  std::string frontiers = "map";  // "map" (Umari and Mukhopadhyay's frontiers) or "coverage"
};

struct ExecParams {
  double keep_margin = 0.2;    // a new plan replaces the current one only if this much better
  double cycle_s = 1.0;        // planning period
  double min_cycle_s = 0.5;    // shortest time between cycles, even when replanning early
  double window_m = 32.0;      // side of the cost-grid window around the robot
  double goal_reach_m = 0.7;   // the end of x_A* counts as reached within this
  double safety_margin_m = 0.1;   // the safety layer keeps scan points this far outside the footprint
  double safety_horizon_s = 0.6;  // over this much predicted motion
  double stall_time_s = 1.0;      // commanded but not moving this long: back off
  double backoff_speed_mps = 0.3;
  double backoff_time_s = 1.5;
  double blocked_time_s = 1.5;    // the safety layer overriding the plan this long: the plan failed
  double blacklist_s = 20.0;      // a failed goal is not chosen again for this long
  double blacklist_radius_m = 1.5;
  double recovery_turn_rps = 0.8; // turn in place when no policy exists
  // The progress watchdog (like explore_lite's progress timeout): a global target the route to
  // which has not shortened by progress_m within progress_timeout_s is blacklisted.
  double progress_timeout_s = 15.0;
  double progress_m = 1.0;
  // The stuck watchdog: within stuck_radius_m for stuck_time_s with a plan, the stretch of x_A*
  // just ahead is marked impassable (nogo_radius_m) for blacklist_s and the goal blacklisted.
  double idle_timeout_s = 15.0;  // the local policy active this long without new believed coverage: goal blacklisted
  double target_budget_s = 60.0;  // a frontier targeted this long in all, not reached: given up for 3 x blacklist_s
  double kino_period_s = 0.4;     // x_kino is solved again this often while tracking (every other scan)
  double stuck_time_s = 20.0;
  double stuck_radius_m = 2.0;
  double nogo_radius_m = 0.6;
};

struct PlannerConfig {
  std::string kind = "mldm";  // mldm | hcp | nbv | hfe
  MapParams map;
  CostParams cost;
  FrontierParams frontier;
  LocalIrmParams local_irm;
  LocalPolicyParams local;
  GlobalIrmParams global_irm;
  GlobalPolicyParams global;
  KinoParams kino;
  MldmParams mldm;
  HcpParams hcp;
  NbvParams nbv;
  HfeParams hfe;
  ExecParams exec;
};

// Binds every planner parameter to "planner.<group>.<name>" (docs/CONFIG.md).
void RegisterPlannerConfig(sim::ConfigRegistry& registry, PlannerConfig& config);

enum class PolicyKind : std::uint8_t { kNone, kLocal, kGlobal };
const char* PolicyName(PolicyKind k);

// One policy as evaluated in a cycle: the terms of Algorithm 1.
struct PolicyEval {
  bool found = false;
  double utility = 0.0;      // U (Eq. 3)
  double risk = 0.0;         // J (Section IV-C)
  double discrepancy = 0.0;  // D (Eq. 9)
  double history = 0.0;      // h
  double p_hat = 0.0;        // h / (J D) (Eq. 8)
  sim::Vec2 goal;
  int frontier = -1;         // global: the frontier node
  std::vector<sim::Vec2> route;  // the policy itself: local path cells, or graph nodes to the frontier
  std::vector<sim::Vec2> astar_path;
  KinoResult kino;
};

struct Decision {
  double time_s = 0.0;
  PolicyKind chosen = PolicyKind::kNone;
  std::string reason;  // argmax | j_max | d_max | only | committed | none | ...
  PolicyEval local, global;
  std::vector<std::pair<sim::Vec2, double>> frontiers;  // the global IRM's frontier nodes and gains (recorded runs only)
};

class Planner final : public Controller {
 public:
  Planner(const PlannerConfig& config, const sim::World& world, std::uint64_t seed);
  std::string name() const override { return config_.kind; }
  sim::VelocityCommand Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) override;
  std::unique_ptr<Controller> Clone() const override { return std::make_unique<Planner>(*this); }

  const RobotMap& map() const { return map_; }
  const GlobalIrm& global_irm() const { return irm_; }
  const Decision& last_decision() const { return last_; }
  PolicyKind active() const { return active_; }
  int switches_local_to_global() const { return switches_l2g_; }
  int switches_global_to_local() const { return switches_g2l_; }
  int cycles() const { return cycles_; }
  // A stress tester's disturbance of the global IRM's updates, from now on (planner/graph_disturbance.h).
  void DisturbGraph(const GraphDisturbanceStep& step, double now_s) { graph_disturbance_.Schedule(step, now_s); }
  const GraphDisturbance& graph_disturbance() const { return graph_disturbance_; }
  void StartRecording() override;
  // One "decision" record per cycle, and "overlay" records: the final global IRM (edges,
  // breadcrumbs, frontiers) and the last plan (docs/FORMATS.md).
  std::vector<nlohmann::json> LogRecords() const override;

 private:
  void Cycle(const sim::World& world, const sim::EpisodeState& state);
  PolicyEval EvaluateLocal(const sim::EpisodeState& state, const CostGrid& costs);
  PolicyEval EvaluateGlobal(const sim::EpisodeState& state, const CostGrid& costs, const GridDistances& distances,
                            const GlobalIrm::Paths& paths, int forced_frontier);
  // x_A* (into eval) to the farthest point of route[first..] that the grid reaches inside the
  // window, exactly or within the reach tolerance, and that is not already reached; a failed
  // attempt max_depth or more points from the far end stops the search. Returns the index used,
  // or -1.
  int PlanAlongRoute(const sim::EpisodeState& state, const CostGrid& costs, const GridDistances& distances,
                     const std::vector<sim::Vec2>& route, std::size_t first, const std::vector<double>* risk_to_go,
                     std::size_t max_depth, PolicyEval& eval);
  // The global policy over a cost grid of the whole map, when the graph offers nothing.
  PolicyEval FallbackGlobal(const sim::EpisodeState& state, const CostGrid& window, const GridDistances& near);
  bool PlanTo(const sim::EpisodeState& state, const CostGrid& costs, const std::vector<sim::Vec2>& route, PolicyEval& eval,
              double risk_beyond);
  void Score(PolicyEval& e, const std::deque<std::pair<double, bool>>& history, double now) const;
  void Activate(PolicyKind kind, const PolicyEval& eval);
  sim::VelocityCommand Track(const sim::World& world, const sim::EpisodeState& state);
  // The last guard against what the map missed: the command's predicted footprint must stay
  // clear of the current scan's points; otherwise turn in place, back off, or stop.
  sim::VelocityCommand Guard(const sim::EpisodeState& state, sim::VelocityCommand cmd) const;

  PlannerConfig config_;
  sim::RobotParams robot_;
  double lidar_range_m_;
  sim::TerrainSensorParams terrain_sensor_;
  RobotMap map_;
  FrontierCache frontier_cache_;  // ExtractFrontiers on map_, redone only where it changed
  GlobalIrm irm_;
  GraphDisturbance graph_disturbance_;
  sim::Rng rng_;
  double next_cycle_s_ = 0.0;
  double last_cycle_s_ = -1e9;
  int cycles_ = 0;
  PolicyKind active_ = PolicyKind::kNone;
  std::vector<sim::Vec2> path_;  // x_A* being tracked
  std::vector<sim::Vec2> local_plan_;  // the local policy's cells behind the current local x_A*
  int global_frontier_ = -1;     // the frontier of the current global plan
  KinoResult kino_;              // the latest x_kino,
  double kino_time_s_ = -1e9;    // solved then,
  bool kino_fresh_ = true;       // or from a new plan, not yet solved from the robot's pose
  std::deque<std::pair<double, bool>> local_history_, global_history_;
  int committed_frontier_ = -1;  // HCP / HFE: the frontier kept until reached
  sim::Vec2 committed_goal_;
  sim::Vec2 nbv_goal_;
  bool has_nbv_goal_ = false;
  int switches_l2g_ = 0, switches_g2l_ = 0;
  Decision last_;
  std::shared_ptr<std::vector<Decision>> recorded_;
  sim::VelocityCommand last_command_;
  std::shared_ptr<const CostGrid> costs_;  // the latest cycle's cost grid (immutable, shared by copies)
  double stalled_since_s_ = -1.0;  // the stall check's window: since then,
  sim::Pose2 stall_ref_;            // from this pose
  double backoff_until_s_ = -1.0;
  int stalls_ = 0;  // stalls in a row (the escape motion to try next)
  double guarded_since_s_ = -1.0;
  double now_s_ = 0.0;             // time of the current cycle  // the safety layer has been overriding the plan since then
  sim::Vec2 goal_;                 // the end of the current plan
  sim::Vec2 blocked_goal_;         // the goal of the last plan the safety layer stopped
  int blocked_count_ = 0;
  std::vector<std::pair<sim::Vec2, double>> blacklist_;  // goals that failed, until a time
  std::vector<std::pair<sim::Vec2, double>> nogo_;       // places found impassable, until a time
  std::size_t idle_cells_ = 0;
  double idle_since_s_ = 0.0;
  sim::Vec2 stuck_ref_;
  double stuck_since_s_ = 0.0;
  std::vector<sim::Vec2> fallback_route_;  // the last whole-map plan: its route,
  int fallback_frontier_ = -1;              // its frontier,
  double fallback_utility_ = 0.0;           // its U,
  double fallback_until_s_ = 0.0;           // kept until then at most
  std::vector<std::pair<int, double>> target_time_;  // seconds each frontier has been the global target
  double watch_last_s_ = 0.0;
  int watched_frontier_ = -1;      // the progress watchdog's target,
  double watched_best_m_ = 0.0;    // the shortest route to it so far,
  double watched_since_s_ = 0.0;   // and when that was
  void Watchdog(const Decision& d, sim::Vec2 robot, double now);
  bool Blacklisted(sim::Vec2 p, double now) const;
};

}  // namespace mldm::planner
