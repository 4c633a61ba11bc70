// The watchdogs of the executor, run after every planning cycle (docs/PLANNER.md,
// "Robustness"): stuck in place with a plan, a local policy that covers nothing, a global
// target that keeps being chosen and not reached, and a route that does not shorten.
#include <algorithm>
#include <cmath>

#include "planner/planner.h"

namespace mldm::planner {

void Planner::Watchdog(const Decision& d, sim::Vec2 r, double now) {
  const PlannerConfig& cfg = setup_->config;
  const ExecParams& x = cfg.exec;
  const ActivePlan& plan = state_.plan;
  Avoidance& avoid = state_.avoid;
  StuckWatchdog& stuck = state_.stuck;
  IdleWatchdog& idle = state_.idle;
  ProgressWatchdog& progress = state_.progress;
  // Stuck in place with a plan (a passage the map shows open but the robot cannot pass): the
  // stretch of x_A* just ahead is marked impassable for a while, and the goal given up.
  if (sim::Norm(r - stuck.ref) > x.stuck_radius_m || d.chosen == PolicyKind::kNone) {
    stuck.ref = r;
    stuck.since_s = now;
  } else if (now - stuck.since_s >= x.stuck_time_s) {
    double along = 0.0;
    sim::Vec2 ahead = plan.path.empty() ? plan.goal : plan.path.back();
    for (std::size_t i = 1; i < plan.path.size(); ++i) {
      along += sim::Norm(plan.path[i] - plan.path[i - 1]);
      if (along >= 1.0 + x.nogo_radius_m) {
        ahead = plan.path[i];
        break;
      }
    }
    if (sim::Norm(ahead - r) > x.nogo_radius_m) avoid.nogo.emplace_back(ahead, now + x.blacklist_s);
    avoid.GiveUp(plan.goal, now, x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
    if (d.chosen == PolicyKind::kGlobal) avoid.GiveUp(d.global.goal, now, x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
    stuck.ref = r;
    stuck.since_s = now;
  }
  // The local policy pacing about without covering anything (its reward lies where the robot
  // cannot see from): its goal area is given up for a while. The time counts while the local
  // policy is followed, summed over the cycles until the believed coverage grows: a planner
  // that alternates between the policies (MLDM) must not reset it with every switch.
  const double since_last = std::min(now - idle.last_s, x.cycle_s);
  idle.last_s = now;
  if (state_.map.seen_cells() > idle.seen_cells || !state_.selector->WatchesLocalIdle()) {
    idle.seen_cells = state_.map.seen_cells();
    idle.local_s = 0.0;
  } else if (d.chosen == PolicyKind::kLocal && (idle.local_s += since_last) >= x.idle_timeout_s) {
    // What it was after cannot be covered from where the robot can go (behind a drop-off's
    // risky rim, say): the area around the goal is written off as covered, so that neither
    // policy keeps chasing it.
    const sim::GridSpec& g = state_.map.grid();
    const double radius = cfg.local.view_radius_m;
    const int cr = static_cast<int>(std::ceil(radius / g.resolution_m));
    for (const sim::Vec2 q : {plan.goal, d.local.goal}) {
      const int cx = g.CellX(q.x), cy = g.CellY(q.y);
      for (int y = cy - cr; y <= cy + cr; ++y)
        for (int xx = cx - cr; xx <= cx + cr; ++xx)
          if (g.Contains(xx, y) && sim::Norm(g.Center(xx, y) - q) <= radius) state_.map.SetSeen(xx, y);
    }
    avoid.GiveUp(plan.goal, now, x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
    idle.seen_cells = state_.map.seen_cells();
    idle.local_s = 0.0;
  }
  if (d.chosen != PolicyKind::kGlobal) return;
  // A frontier that keeps being chosen and keeps not being reached (the choice alternating
  // between it and others, each resetting the progress watchdog below): after target_budget_s
  // of being the target in all, it is given up for longer.
  {
    const double dt = std::min(now - progress.last_s, x.cycle_s);
    progress.last_s = now;
    auto it = std::find_if(progress.target_time.begin(), progress.target_time.end(), [&](const auto& e) { return e.first == d.global.frontier; });
    if (it == progress.target_time.end()) {
      progress.target_time.emplace_back(d.global.frontier, 0.0);
      it = progress.target_time.end() - 1;
    }
    it->second += dt;
    if (it->second >= x.target_budget_s) {
      avoid.GiveUp(d.global.goal, now, 3 * x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
      progress.target_time.erase(it);
    }
  }
  double remaining = 0.0;
  sim::Vec2 prev = r;
  for (const sim::Vec2 q : d.global.route) {
    remaining += sim::Norm(q - prev);
    prev = q;
  }
  if (d.global.frontier != progress.frontier || remaining < progress.best_m - x.progress_m) {
    progress.frontier = d.global.frontier;
    progress.best_m = remaining;
    progress.since_s = now;
  } else if (now - progress.since_s >= x.progress_timeout_s) {
    avoid.GiveUp(d.global.goal, now, x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
    progress.frontier = -1;
  }
}

}  // namespace mldm::planner
