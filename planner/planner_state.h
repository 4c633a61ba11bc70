/// @file
/// The planner's whole state, as a value: the default copy is a snapshot (the stress tester
/// keeps one per search-tree node), so every member is a copyable value or an immutable shared
/// one, and nothing can be left out of a copy. The members are grouped into the parts the
/// executor's layers own (docs/PLANNER.md, "Robustness", says what each watchdog does).
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "planner/astar.h"
#include "planner/frontier.h"
#include "planner/global_irm.h"
#include "planner/goal_selector.h"
#include "planner/graph_disturbance.h"
#include "planner/kinodynamic.h"
#include "planner/policy.h"
#include "planner/robot_map.h"
#include "sim/episode.h"

namespace mldm::planner {

/// When planning cycles run.
struct CycleClock {
  double next_s = 0.0;   ///< the next cycle is due then (sooner when a plan ends or fails)
  double last_s = -1e9;  ///< the last one ran then
  double now_s = 0.0;    ///< the time of the current (latest) cycle
  int count = 0;         ///< cycles so far
};

/// The plan being followed.
/// A switch of policy followed by another within this long changed little of where the robot
/// went: such switches are counted apart (docs/PLANNER.md, "Switching").
inline constexpr double kUndoneWithin_s = 5.0;

struct ActivePlan {
  PolicyKind active = PolicyKind::kNone;  ///< the last active policy (kept through cycles without one)
  std::vector<sim::Vec2> path;            ///< x_A* being tracked (empty: no plan)
  std::vector<sim::Vec2> local_plan;      ///< the local policy's cells behind the current local x_A*
  int global_frontier = -1;               ///< the frontier of the current global plan
  sim::Vec2 goal;                         ///< the end of the current plan
  std::shared_ptr<const CostGrid> costs;  ///< the latest cycle's cost grid (immutable, shared by copies)
  int switches_l2g = 0, switches_g2l = 0;  ///< policy switches so far, each way
  int switches_undone = 0;                 ///< of them, switches undone by the next within kUndoneWithin_s
  double last_switch_s = -1e9;             ///< when the last switch happened
};

/// The receding-horizon tracker of x_A*: the latest x_kino and the command it gave.
struct Tracker {
  KinoResult kino;            ///< the latest x_kino,
  double kino_time_s = -1e9;  ///< solved then,
  bool kino_fresh = true;     ///< or from a new plan, not yet solved from the robot's pose
  sim::VelocityCommand command;  ///< the last command given
};

/// Places avoided for a while: goals that failed, and places found impassable.
struct Avoidance {
  std::vector<std::pair<sim::Vec2, double>> blacklist;  ///< goals that failed, until a time
  std::vector<std::pair<sim::Vec2, int>> failures;      ///< every goal given up on, and how often
  std::vector<std::pair<sim::Vec2, double>> nogo;       ///< places found impassable, until a time
  /// Whether p lies within `radius` of a goal blacklisted at `now`.
  bool Blacklisted(sim::Vec2 p, double now, double radius) const;
  /// Gives up on `goal` for period_s at its first failure within `radius` of it, and twice as long
  /// at each failure after (at most 2^max_doublings periods): a goal that keeps failing (a
  /// frontier behind a drop-off, say) is tried ever more seldom instead of on a fixed beat.
  void GiveUp(sim::Vec2 goal, double now, double period_s, double radius, int max_doublings);
};

/// The last whole-map plan (PlanningCycle::FallbackGlobal), followed while its frontier lasts.
struct FallbackPlan {
  std::vector<sim::Vec2> route;
  int frontier = -1;
  double utility = 0.0;  ///< its U
  double until_s = 0.0;  ///< kept until then at most
};

/// Stall recovery: commanded to move, yet not moving; back off with escape motions.
struct StallRecovery {
  double since_s = -1.0;  ///< the stall check's window: since then,
  sim::Pose2 ref;         ///< from this pose
  double backoff_until_s = -1.0;
  int stalls = 0;  ///< stalls in a row (the escape motion to try next)
};

/// The safety layer overriding the plan: for how long, and the goals it stopped in a row.
struct GuardOverride {
  double since_s = -1.0;  ///< overriding since then (< 0: not now)
  sim::Vec2 blocked_goal;  ///< the goal of the last plan it stopped
  int blocked_count = 0;
  double make_room_until_s = -1.0;  ///< after a plan it stopped: making room until then
};

/// The stuck watchdog: within exec.stuck_radius_m of `ref` since `since_s` with a plan.
struct StuckWatchdog {
  sim::Vec2 ref;
  double since_s = 0.0;
};

/// The idle watchdog: the local policy covering nothing of the map since `since_s`.
struct IdleWatchdog {
  std::size_t seen_cells = 0;  ///< the map's believed coverage when it last grew,
  double local_s = 0.0;        ///< and the time the local policy has been followed since
  double last_s = 0.0;         ///< the last cycle's time
};

/// The progress watchdog and the target budget of global targets.
struct ProgressWatchdog {
  std::vector<std::pair<int, double>> target_time;  ///< seconds each frontier has been the global target
  double last_s = 0.0;       ///< the budget was counted up to then
  int frontier = -1;         ///< the watched target,
  double best_m = 0.0;       ///< the shortest route to it so far,
  double since_s = 0.0;      ///< and when that was
};

struct PlannerState {
  /// What the robot knows and has planned on.
  RobotMap map;
  FrontierCache frontiers;  ///< ExtractFrontiers on map, redone only where it changed
  GlobalIrm irm;
  GraphDisturbance graph_disturbance;  ///< a stress tester's edits of the graph's updates
  /// The kind's own state (planner/goal_selector.h).
  ClonedPtr<GoalSelector> selector;
  /// The executor's.
  CycleClock clock;
  ActivePlan plan;
  Tracker tracker;
  Avoidance avoid;
  FallbackPlan fallback;
  StallRecovery stall;
  GuardOverride guard;
  StuckWatchdog stuck;
  IdleWatchdog idle;
  ProgressWatchdog progress;
  /// The latest decision, and every one since StartRecording when recording.
  Decision last;
  bool recording = false;
  bool record_irm = false;  ///< each recorded decision keeps the global IRM too
  std::vector<Decision> recorded;

  explicit PlannerState(RobotMap m) : map(std::move(m)) {}
};

}  // namespace mldm::planner
