/// @file
/// Disturbances of the global IRM's updates: dropped, delayed (held back) and spurious nodes and
/// edges. GlobalIrm::ComputeUpdates proposes the updates that bring the graph in line with the
/// map; GraphDisturbance::Perturb edits them before GlobalIrm::Apply. That is the one place a
/// stress tester (search/robot_system.h) reaches the graph; with nothing scheduled it does nothing.
#pragma once

#include <vector>

#include "planner/global_irm.h"

namespace mldm::planner {

/// One step's graph disturbance, as the stress tester samples it.
struct GraphDisturbanceStep {
  bool drop = false;        ///< drop one node or edge addition of the next cycle that has one, for good
  double drop_pick = 0.0;   ///< which one: the addition at floor(drop_pick * n) of the n candidates, in [0, 1)
  double hold_s = 0.0;      ///< > 0: hold back every update for this long
  bool spurious = false;    ///< add a frontier node that the map does not have
  sim::Vec2 spurious_at;    ///< ... here,
  double spurious_gain_m2 = 0.0;  ///< ... promising this gain,
  double spurious_life_s = 0.0;   ///< ... kept this long (unless the robot comes within reach of it)
};

class GraphDisturbance {
 public:
  /// Adds a step's disturbance to what is pending (holds extend, one-shots wait for their cycle).
  void Schedule(const GraphDisturbanceStep& step, double now_s);
  /// Whether Perturb could change anything.
  bool Active() const;
  /// Edits `updates` (from irm.ComputeUpdates, about to be applied):
  /// - while held back, drops them all (the graph stands still; the map goes on);
  /// - never lets a dropped frontier come back within match_m of where it was, nor a dropped
  ///   edge between the same places;
  /// - keeps live spurious frontiers and their edges from removal;
  /// - applies a pending drop to one node (frontier) or edge addition, chosen by drop_pick;
  /// - adds a pending spurious frontier, linked by a straight edge to the breadcrumb nearest the
  ///   robot.
  void Perturb(std::vector<GraphUpdate>& updates, const GlobalIrm& irm, sim::Vec2 robot, double now_s, double match_m,
               double reach_m);

  int dropped() const { return static_cast<int>(dropped_nodes_.size() + dropped_edges_.size()); }
  int spurious_added() const { return spurious_added_; }
  double held_until_s() const { return hold_until_s_; }

 private:
  struct Live {
    int id;
    double until_s;
  };
  bool pending_drop_ = false;
  double drop_pick_ = 0.0;
  double hold_until_s_ = -1.0;
  std::vector<GraphDisturbanceStep> pending_spurious_;
  std::vector<sim::Vec2> dropped_nodes_;
  std::vector<std::pair<sim::Vec2, sim::Vec2>> dropped_edges_;
  std::vector<Live> spurious_;
  int spurious_added_ = 0;
};

}  // namespace mldm::planner
