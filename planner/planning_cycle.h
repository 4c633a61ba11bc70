/// @file
/// One planning cycle as a planner kind's selector sees it (planner/goal_selector.h): where the
/// robot is, what it knows, and the shared solvers that turn a coverage policy into a plan
/// (the paper, Sections III and IV): the local IRM's policy (Eq. 1), the global IRM's frontier
/// policy (Eq. 2), x_A* by A* and x_kino by the kinodynamic planner, with J and D (Section IV-C,
/// Eq. 9) filled in. The executor (planner/planner.h) builds one per cycle, after the cost grid,
/// the frontiers and the global IRM are up to date.
#pragma once

#include <optional>
#include <vector>

#include "planner/planner_config.h"
#include "planner/planner_state.h"
#include "sim/episode.h"
#include "sim/params.h"

namespace mldm::planner {

/// What a planner knows of its robot and sensors, fixed for an episode.
struct RobotModel {
  sim::RobotParams robot;
  double lidar_range_m = 0.0;
  sim::TerrainSensorParams terrain_sensor;
};

/// How the global policy picks among the frontiers.
struct GlobalQuery {
  int frontier = -1;            ///< only this frontier (a committed one); -1: every frontier
  bool gain_per_metre = false;  ///< rank by gain / (path length + 1), HFE's greedy look-ahead, not by U (Eq. 2)
  bool near_frontiers = false;  ///< frontiers nearer than global.min_distance_m too (else left to the local policy)
};

class PlanningCycle {
 public:
  PlanningCycle(const PlannerConfig& config, const RobotModel& model, PlannerState& state, const sim::EpisodeState& episode,
                const CostGrid& costs, const GridDistances& distances);

  double now() const { return state_.clock.now_s; }
  sim::Vec2 robot() const { return episode_.estimated_pose.position(); }
  const sim::EpisodeState& episode() const { return episode_; }
  const PlannerConfig& config() const { return config_; }
  const RobotMap& map() const { return state_.map; }
  const GlobalIrm& irm() const { return state_.irm; }
  const CostGrid& costs() const { return costs_; }
  PolicyKind active() const { return state_.plan.active; }  // the policy followed before this cycle
  bool Blacklisted(sim::Vec2 p) const;

  /// The local IRM's coverage policy (Eq. 1) up to its goal, kept over a new one unless that is
  /// exec.keep_margin better, with x_A* to the goal and x_kino along it.
  PolicyEval EvaluateLocal();
  /// The global IRM's frontier policy (Eq. 2): the best of up to three candidate frontiers that
  /// a plan reaches, x_A* to the farthest point of its graph route inside the window; J adds the
  /// graph's risk beyond. Candidates that no plan reaches are blacklisted for half a period.
  PolicyEval EvaluateGlobal(const GlobalQuery& query = {});
  /// x_A* to the farthest point of `route` that A* reaches (at most four tried, from the far
  /// end), with J (plus risk_beyond) and x_kino: a plan of `eval`, or false.
  bool PlanTo(const std::vector<sim::Vec2>& route, PolicyEval& eval, double risk_beyond);
  /// The global policy over a cost grid of the whole map (the executor's fallback when a kind's
  /// selector finds nothing while frontiers remain): the last whole-map route while its frontier
  /// lasts, else a new one to the frontier of best U.
  PolicyEval FallbackGlobal();

 private:
  const GlobalIrm::Paths& GraphPaths();  ///< the graph's shortest paths from the robot, once a cycle
  /// x_A* (into eval) to the farthest point of route[first..] that the grid reaches inside the
  /// window, exactly or within the reach tolerance, and that is not already reached; a failed
  /// attempt max_depth or more points from the far end stops the search. Returns the index used,
  /// or -1.
  int PlanAlongRoute(const CostGrid& costs, const GridDistances& distances, const std::vector<sim::Vec2>& route,
                     std::size_t first, const std::vector<double>* risk_to_go, std::size_t max_depth, PolicyEval& eval);
  bool PlanOn(const CostGrid& costs, const std::vector<sim::Vec2>& route, PolicyEval& eval, double risk_beyond);

  const PlannerConfig& config_;
  const RobotModel& model_;
  PlannerState& state_;
  const sim::EpisodeState& episode_;
  const CostGrid& costs_;
  const GridDistances& distances_;
  std::optional<GlobalIrm::Paths> paths_;
};

/// A frontier kept as the global target until the robot comes within reach of it (HCP, HFE; MLDM
/// keeps its global candidate so, planner.mldm.keep_global).
struct CommittedFrontier {
  int frontier = -1;
  sim::Vec2 goal;
  /// While the committed frontier is alive and farther than reach_m: its global policy into
  /// `out`. Otherwise, or when no plan reaches it, the commitment ends. Returns whether a plan
  /// reaches it.
  bool Keep(PlanningCycle& cycle, double reach_m, GlobalQuery query, PolicyEval& out);
  /// Keep into d.global and, when a plan reaches the frontier, the choice (reason "committed").
  /// Returns whether it chose.
  bool Pursue(PlanningCycle& cycle, double reach_m, GlobalQuery query, Decision& d);
  void Commit(const PolicyEval& global) {
    frontier = global.frontier;
    goal = global.goal;
  }
};

}  // namespace mldm::planner
