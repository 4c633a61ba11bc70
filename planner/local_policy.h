/// @file
/// The local IRM and the local coverage policy. The local IRM is a rolling grid of 1 m cells
/// around the robot (default 24 m x 24 m), aligned to a fixed lattice so that it does not jitter
/// as the robot moves; each cell carries whether the robot can stand there, the area in it the
/// robot has not yet covered, and its CVaR risk. The local policy is a receding-horizon beam
/// search over paths on that grid maximizing the discounted coverage reward of Eq. 1.
#pragma once

#include <vector>

#include "planner/astar.h"

namespace mldm::planner {

struct LocalIrmParams {
  double size_m = 24.0;
  double cell_m = 1.0;
};

struct LocalCell {
  bool traversable = false;  ///< the cost grid does not block the cell's centre
  bool opaque = false;       ///< holds an occupied map cell: blocks the view
  float uncovered_m2 = 0.0f; ///< map cells in it not yet covered (as the robot believes), occupied ones excepted
  float risk = 0.0f;         ///< highest perceived risk of its map cells
};

class LocalIrm {
 public:
  LocalIrm() = default;
  /// Built from the robot map and the cost grid (which must cover the window) around `center`.
  LocalIrm(const RobotMap& map, const CostGrid& costs, sim::Vec2 center, const LocalIrmParams& params);

  const sim::GridSpec& grid() const { return grid_; }
  const LocalCell& At(int ix, int iy) const { return cells_[grid_.Index(ix, iy)]; }
  double TotalUncoveredM2() const;

 private:
  sim::GridSpec grid_;
  std::vector<LocalCell> cells_;
};

struct LocalPolicyParams {
  int horizon = 12;          ///< T^l: steps of one cell
  double discount = 0.9;     ///< gamma_l
  int beam_width = 24;
  double view_radius_m = 3.0;  ///< reward: uncovered area within this radius of each path node
  double min_reward_m2 = 2.0;  ///< below this utility no local policy is found
  double goal_share = 0.9;     ///< the goal is where this share of the reward has been collected
  double min_goal_distance_m = 2.0;  ///< ... but no nearer to the robot than this
};

struct LocalPolicy {
  bool found = false;
  std::vector<sim::Vec2> path;  ///< cell centres from the robot's cell (the policy pi^l)
  std::size_t goal_index = 0;   ///< where 90% of its reward has been collected: the goal for x_A*
  double utility = 0.0;         ///< U of Eq. 3 for this policy: the discounted reward of Eq. 1
  double risk = 0.0;            ///< J: the sum over its edges of rho_ij = mean cell risk * length
};

/// The discounted reward of Eq. 1 of a given path (cell centres from the robot's cell), as the
/// beam search scores it: used to compare the current plan with a new one.
double PathUtility(const LocalIrm& irm, const std::vector<sim::Vec2>& path, const LocalPolicyParams& params);

/// Eq. 1: argmax over paths of sum_t gamma^t r_t, r_t the newly covered area at step t (each
/// cell's area counted once per path). Beam search, ties broken by a fixed action order.
LocalPolicy SolveLocalPolicy(const LocalIrm& irm, sim::Vec2 robot, const LocalPolicyParams& params);

}  // namespace mldm::planner
