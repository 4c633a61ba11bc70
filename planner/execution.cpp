// The execution layer shared by every planner kind: tracking x_A* with receding-horizon
// x_kino, the safety layer (Guard) and the recovery from stalls and from plans the safety layer
// keeps stopping (docs/PLANNER.md, "Robustness").
#include <algorithm>
#include <cmath>

#include "planner/planner.h"

namespace mldm::planner {

sim::VelocityCommand Planner::Guard(const sim::EpisodeState& state, sim::VelocityCommand cmd) const {
  const ExecParams& x = setup_->config.exec;
  auto points = ScanPoints(state.scan);
  double hx = 0, hy = 0;
  // Predict the motion in the robot's frame (the scan's frame) and test each pose's footprint.
  auto safe = [&](const sim::VelocityCommand& c) {
    const int steps = 4;
    const double dt = x.safety_horizon_s / steps;
    sim::Pose2 q{0, 0, 0};
    for (int k = 1; k <= steps; ++k) {
      const double phi = q.theta + 0.5 * c.omega_rps * dt;
      q = {q.x + c.v_mps * std::cos(phi) * dt, q.y + c.v_mps * std::sin(phi) * dt, q.theta + c.omega_rps * dt};
      const double cs = std::cos(q.theta), sn = std::sin(q.theta);
      for (const sim::Vec2 p : points) {
        const double dx = p.x - q.x, dy = p.y - q.y;
        if (std::fabs(cs * dx + sn * dy) < hx && std::fabs(-sn * dx + cs * dy) < hy) return false;
      }
    }
    return true;
  };
  const double turn_rate = cmd.omega_rps != 0.0 ? cmd.omega_rps : x.recovery_turn_rps;
  const sim::VelocityCommand options[] = {cmd, {0.0, turn_rate}, {-x.backoff_speed_mps, 0.0}, {0.0, -turn_rate}};
  // The full margin first; when the robot is already closer than that, smaller ones, so that
  // it can always move away rather than freeze.
  for (double margin : {x.safety_margin_m, x.safety_margin_m / 3, 0.0}) {
    hx = setup_->model.robot.length_m / 2 + margin;
    hy = setup_->model.robot.width_m / 2 + margin;
    for (const auto& o : options)
      if (safe(o)) return o;
  }
  // Already touching, or range noise puts points inside the footprint: judge the motions by the
  // points outside it now, the caller's first; failing that, the one that frees most points.
  const double b = x.backoff_speed_mps;
  const sim::VelocityCommand escapes[] = {cmd, {-b, 0.0}, {b, 0.0}, {-b, turn_rate}, {-b, -turn_rate}, {b, turn_rate}, {b, -turn_rate}};
  {
    const auto all = points;
    std::erase_if(points, [&](sim::Vec2 p) { return std::fabs(p.x) < hx && std::fabs(p.y) < hy; });
    if (points.size() < all.size())
      for (const auto& o : escapes)
        if (safe(o)) return o;
    points = all;
  }
  auto inside = [&](const sim::VelocityCommand& c) {
    const double dt = x.safety_horizon_s / 2;
    const double phi = 0.5 * c.omega_rps * dt;
    const sim::Pose2 q{c.v_mps * std::cos(phi) * dt, c.v_mps * std::sin(phi) * dt, c.omega_rps * dt};
    const double cs = std::cos(q.theta), sn = std::sin(q.theta);
    int count = 0;
    for (const sim::Vec2 p : points) {
      const double dx = p.x - q.x, dy = p.y - q.y;
      count += std::fabs(cs * dx + sn * dy) < hx && std::fabs(-sn * dx + cs * dy) < hy;
    }
    return count;
  };
  const sim::VelocityCommand* best = &escapes[0];
  int fewest = inside(*best);
  for (const auto& o : escapes)
    if (const int n = inside(o); n < fewest) {
      fewest = n;
      best = &o;
    }
  return *best;
}

sim::VelocityCommand Planner::Track(const sim::World& world, const sim::EpisodeState& state) {
  const PlannerConfig& cfg = setup_->config;
  const ExecParams& x = cfg.exec;
  StallRecovery& stall = state_.stall;
  ActivePlan& plan = state_.plan;
  Tracker& tracker = state_.tracker;
  GuardOverride& guard = state_.guard;
  CycleClock& clock = state_.clock;
  Avoidance& avoid = state_.avoid;
  const sim::Pose2 pose = state.estimated_pose;
  const double now = state.time_s(world);
  // Stall: commanded to move for stall_time_s, yet the estimated pose has hardly changed
  // (pushing against something, wedged). Back off a little.
  const bool commanded = std::fabs(tracker.command.v_mps) > 0.05 || std::fabs(tracker.command.omega_rps) > 0.05;
  if (!commanded || stall.since_s < 0.0) {
    stall.since_s = commanded ? now : -1.0;
    stall.ref = pose;
  } else if (now - stall.since_s >= x.stall_time_s) {
    const bool moved = sim::Norm(pose.position() - stall.ref.position()) > 0.05 ||
                       std::fabs(sim::WrapAngle(pose.theta - stall.ref.theta)) > 0.05;
    if (!moved && now >= stall.backoff_until_s) {
      stall.backoff_until_s = now + x.backoff_time_s;
      ++stall.stalls;  // each stall in a row tries the next escape motion
      clock.next_s = stall.backoff_until_s;  // plan afresh once free
    }
    stall.since_s = now;
    stall.ref = pose;
  }
  if (now < stall.backoff_until_s) {
    // Straight back first; when that stalls too (wedged at an angle), back off turning either
    // way, then forward the same ways, then turn in place.
    const double b = x.backoff_speed_mps, w = x.recovery_turn_rps;
    const sim::VelocityCommand escapes[] = {{-b, 0}, {-b, w}, {-b, -w}, {b, 0}, {b, w}, {b, -w}, {0, w}, {0, -w}};
    return Guard(state, escapes[(stall.stalls - 1) % 8]);
  }
  if (stall.stalls > 0 && now - stall.backoff_until_s > 5.0) stall.stalls = 0;  // free for a while: start over

  if (plan.path.empty()) {
    // No plan: look around for a way by turning in place; where the robot is too near something
    // to turn, first move along its heading toward the side with more room.
    const sim::VelocityCommand turn{0.0, x.recovery_turn_rps};
    const sim::VelocityCommand g = Guard(state, turn);
    if (g.v_mps == turn.v_mps && g.omega_rps == turn.omega_rps) return g;
    double front = INFINITY, back = INFINITY;
    for (const sim::Vec2 p : ScanPoints(state.scan)) (p.x >= 0 ? front : back) = std::min(p.x >= 0 ? front : back, sim::Norm(p));
    return Guard(state, {front >= back ? x.backoff_speed_mps : -x.backoff_speed_mps, 0.0});
  }
  if (sim::Norm(plan.path.back() - pose.position()) < x.goal_reach_m) {
    plan.path.clear();
    clock.next_s = 0.0;  // plan again at once
    return {0.0, 0.0};
  }
  // The rest of x_A* from the point nearest the robot.
  std::size_t nearest = 0;
  double best = INFINITY;
  for (std::size_t i = 0; i < plan.path.size(); ++i) {
    const double d = sim::Norm(plan.path[i] - pose.position());
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  std::vector<sim::Vec2> rest{pose.position()};
  rest.insert(rest.end(), plan.path.begin() + static_cast<std::ptrdiff_t>(std::min(nearest + 1, plan.path.size() - 1)), plan.path.end());
  // Receding horizon: x_kino is solved again every kino_period_s (and after each cycle); in
  // between, the robot plays the latest solution's controls on.
  sim::VelocityCommand cmd;
  const auto step = static_cast<std::size_t>(std::floor((now - tracker.kino_time_s) / cfg.kino.dt_s));
  if (tracker.kino_fresh || now - tracker.kino_time_s >= x.kino_period_s || tracker.kino.controls.empty() ||
      step >= tracker.kino.controls.size()) {
    tracker.kino = PlanKinodynamic(cfg.kino, setup_->model.robot, pose, state.odometry.v_mps, state.odometry.omega_rps, rest,
                                   plan.costs.get(), &tracker.kino);
    tracker.kino_time_s = now;
    tracker.kino_fresh = false;
    cmd = tracker.kino.controls.front();
  } else {
    cmd = tracker.kino.controls[step];
  }
  const sim::VelocityCommand guarded = Guard(state, cmd);
  if (guarded.v_mps != cmd.v_mps || guarded.omega_rps != cmd.omega_rps) {
    clock.next_s = std::min(clock.next_s, now + 0.2);  // the plan ran into something: replan soon
    if (guard.since_s < 0.0) guard.since_s = now;
    if (now - guard.since_s >= x.blocked_time_s) {
      // The plan cannot be followed: plan afresh, and after three such failures toward the
      // same goal give that goal up for a while.
      guard.blocked_count = sim::Norm(plan.goal - guard.blocked_goal) < x.blacklist_radius_m ? guard.blocked_count + 1 : 1;
      guard.blocked_goal = plan.goal;
      if (guard.blocked_count >= 3) {
        avoid.blacklist.emplace_back(plan.goal, now + x.blacklist_s);
        guard.blocked_count = 0;
      }
      plan.path.clear();
      plan.local_plan.clear();
      guard.since_s = -1.0;
    }
  } else {
    guard.since_s = -1.0;
  }
  return guarded;
}

}  // namespace mldm::planner
