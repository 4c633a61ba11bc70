/// @file
/// The planner's parameters (docs/CONFIG.md): those of the shared stack (the robot map, the
/// cost grid, the IRMs and their policies, the kinodynamic planner, the executor) and, for each
/// planner kind of the registry (planner/registry.h), its own.
#pragma once

#include <any>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include "planner/astar.h"
#include "planner/frontier.h"
#include "planner/global_irm.h"
#include "planner/kinodynamic.h"
#include "planner/local_policy.h"
#include "planner/robot_map.h"
#include "sim/config.h"

namespace mldm::planner {

struct GlobalPolicyParams {
  double discount = 0.95;       ///< gamma_g, per step_m of path (Eq. 2)
  double step_m = 2.0;
  double risk_weight = 2.0;     ///< graph search cost: length + risk_weight * risk
  double min_distance_m = 0.0;  ///< frontiers nearer than this are left to the local policy (0: none)
};

/// The executor shared by every planner kind (planner/planner.h): cycle timing, tracking, the
/// safety layer and the watchdogs.
struct ExecParams {
  double keep_margin = 0.2;    ///< a new plan replaces the current one only if this much better
  double cycle_s = 1.0;        ///< planning period
  double min_cycle_s = 0.5;    ///< shortest time between cycles, even when replanning early
  double window_m = 32.0;      ///< side of the cost-grid window around the robot
  double goal_reach_m = 0.7;   ///< the end of x_A* counts as reached within this
  double safety_margin_m = 0.1;   ///< the safety layer keeps scan points this far outside the footprint
  double safety_horizon_s = 0.6;  ///< over this much predicted motion
  double stall_time_s = 1.0;      ///< commanded but not moving this long: back off
  double backoff_speed_mps = 0.3;
  double backoff_time_s = 1.5;
  double blocked_time_s = 1.5;    ///< the safety layer overriding the plan this long: the plan failed
  double blacklist_s = 20.0;      ///< a failed goal is not chosen again for this long,
  double blacklist_radius_m = 1.5;
  int blacklist_doublings = 4;    ///< twice as long at each failure after the first, up to 2^this times
  double recovery_turn_rps = 0.8; ///< turn in place when no policy exists
  /// The progress watchdog (like explore_lite's progress timeout): a global target the route to
  /// which has not shortened by progress_m within progress_timeout_s is blacklisted.
  double progress_timeout_s = 15.0;
  double progress_m = 1.0;
  double idle_timeout_s = 15.0;  ///< the local policy active this long without new believed coverage: goal blacklisted
  double target_budget_s = 60.0;  ///< a frontier targeted this long in all, not reached: given up for 3 x blacklist_s
  double kino_period_s = 0.4;     ///< x_kino is solved again this often while tracking (every other scan)
  /// The stuck watchdog: within stuck_radius_m for stuck_time_s with a plan, the stretch of x_A*
  /// just ahead is marked impassable (nogo_radius_m) for blacklist_s and the goal blacklisted.
  double stuck_time_s = 20.0;
  double stuck_radius_m = 2.0;
  double nogo_radius_m = 0.6;
};

/// Every registered planner kind's own parameters (`planner.<kind>.*`), each a copyable struct of
/// the kind's choosing, at their defaults until the configuration changes them.
class KindParameters {
 public:
  KindParameters();  ///< every kind of the registry, at its defaults
  /// The parameters of `kind`, which must be registered with parameters of type P.
  template <class P>
  const P& Of(std::string_view kind) const {
    const P* p = std::any_cast<P>(&Find(kind));
    if (!p) throw std::logic_error("planner kind " + std::string(kind) + ": its parameters are of another type");
    return *p;
  }
  std::any& Find(std::string_view kind);
  const std::any& Find(std::string_view kind) const;

 private:
  std::map<std::string, std::any, std::less<>> by_kind_;
};

struct PlannerConfig {
  std::string kind = "mldm";  ///< a name of the registry (planner/registry.h): mldm | hcp | nbv | hfe
  MapParams map;
  CostParams cost;
  FrontierParams frontier;
  LocalIrmParams local_irm;
  LocalPolicyParams local;
  GlobalIrmParams global_irm;
  GlobalPolicyParams global;
  KinoParams kino;
  ExecParams exec;
  KindParameters kinds;
};

/// How far the planner ever reads a cost grid's clearances exactly: the costs compare them with
/// the hard and soft clearances, and the kinodynamic objective interpolates the four cells
/// around a point and acts only below its safe clearance. A distance transform is 1-Lipschitz
/// between cell centres, so if the interpolated value is below the safe clearance, each of the
/// four is below it plus a cell's diagonal; beyond that, bounded values change nothing.
double ClearanceReadUpTo(const PlannerConfig& config, double resolution_m);

/// Binds every planner parameter to `"planner.<group>.<name>"` (docs/CONFIG.md): planner.kind,
/// the shared stack's, then each kind's own under `planner.<kind>`.
void RegisterPlannerConfig(sim::ConfigRegistry& registry, PlannerConfig& config);

}  // namespace mldm::planner
