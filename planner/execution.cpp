// The execution layer shared by every planner kind: tracking x_A* with receding-horizon
// x_kino, the safety layer (Guard) and the recovery from stalls and from plans the safety layer
// keeps stopping (docs/PLANNER.md, "Robustness").
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "planner/planner.h"

namespace mldm::planner {

namespace {

// The motions the safety layer chooses among when the command is not safe: speeds from the
// command's down to backing off, and turn rates from the command's through gentle arcs to
// turning in place either way. Gentle arcs matter beside a wall: turning in place, or on a
// tight arc, swings a corner of the footprint into it, while an arc of radius R swings a
// corner of a footprint of length L out by only about L^2 / 8R.
std::vector<sim::VelocityCommand> Alternatives(const sim::VelocityCommand& cmd, double backoff_mps, double turn_rps) {
  std::vector<double> vs{cmd.v_mps, 0.5 * cmd.v_mps, backoff_mps, 0.5 * backoff_mps, 0.0, -0.5 * backoff_mps, -backoff_mps};
  std::vector<double> ws{cmd.omega_rps, 0.5 * cmd.omega_rps, 0.25 * cmd.omega_rps, 0.0};
  for (double f : {1.0, 0.5, 0.25, 0.125}) {
    ws.push_back(f * turn_rps);
    ws.push_back(-f * turn_rps);
  }
  std::vector<sim::VelocityCommand> out;
  for (double v : vs)
    for (double w : ws) {
      if (v == 0.0 && w == 0.0) continue;  // standing still is no way out
      if (std::none_of(out.begin(), out.end(), [&](const sim::VelocityCommand& c) { return c.v_mps == v && c.omega_rps == w; }))
        out.push_back({v, w});
    }
  return out;
}

}  // namespace

sim::VelocityCommand Planner::Guard(const sim::EpisodeState& state, sim::VelocityCommand cmd) const {
  return GuardAmong(ScanPoints(state.scan), cmd);
}

sim::VelocityCommand Planner::GuardAmong(std::vector<sim::Vec2> points, sim::VelocityCommand cmd) const {
  const ExecParams& x = setup_->config.exec;
  const sim::RobotParams& robot = setup_->model.robot;
  const double half_l = robot.length_m / 2, half_w = robot.width_m / 2;
  // The predicted poses of a motion over the safety horizon, in the robot's frame (the scan's).
  auto poses = [&](const sim::VelocityCommand& c) {
    const int steps = 4;
    const double dt = x.safety_horizon_s / steps;
    std::array<sim::Pose2, 4> out;
    sim::Pose2 q{0, 0, 0};
    for (int k = 0; k < steps; ++k) {
      const double phi = q.theta + 0.5 * c.omega_rps * dt;
      q = {q.x + c.v_mps * std::cos(phi) * dt, q.y + c.v_mps * std::sin(phi) * dt, q.theta + c.omega_rps * dt};
      out[static_cast<std::size_t>(k)] = q;
    }
    return out;
  };
  // Whether every predicted footprint, grown by `margin`, stays clear of the scan's points.
  auto safe = [&](const sim::VelocityCommand& c, double margin) {
    const double hx = half_l + margin, hy = half_w + margin;
    for (const sim::Pose2& q : poses(c)) {
      const double cs = std::cos(q.theta), sn = std::sin(q.theta);
      for (const sim::Vec2 p : points) {
        const double dx = p.x - q.x, dy = p.y - q.y;
        if (std::fabs(cs * dx + sn * dy) < hx && std::fabs(-sn * dx + cs * dy) < hy) return false;
      }
    }
    return true;
  };
  if (safe(cmd, x.safety_margin_m)) return cmd;
  // The safe motion nearest to the command (speeds by the backing-off speed, turn rates by the
  // recovery turn rate), at the full margin first; when the robot is already closer than that,
  // at smaller ones, so that it can always move away rather than freeze.
  const double b = x.backoff_speed_mps, w = x.recovery_turn_rps;
  const std::vector<sim::VelocityCommand> alternatives = Alternatives(cmd, b, w);
  auto deviation = [&](const sim::VelocityCommand& c) {
    const double dv = (c.v_mps - cmd.v_mps) / std::max(b, 1e-3), dw = (c.omega_rps - cmd.omega_rps) / std::max(w, 1e-3);
    return dv * dv + dw * dw;
  };
  for (double margin : {x.safety_margin_m, x.safety_margin_m / 3, 0.0}) {
    if (margin != x.safety_margin_m && safe(cmd, margin)) return cmd;
    const sim::VelocityCommand* best = nullptr;
    double best_deviation = INFINITY;
    for (const auto& o : alternatives)
      if (const double d = deviation(o); d < best_deviation && safe(o, margin)) {
        best_deviation = d;
        best = &o;
      }
    if (best) return *best;
  }
  // Already touching, or range noise puts points inside the footprint: judge the motions by the
  // points outside it now, the caller's first; failing that, the one that frees most points.
  const double turn_rate = cmd.omega_rps != 0.0 ? cmd.omega_rps : w;
  const sim::VelocityCommand escapes[] = {cmd, {-b, 0.0}, {b, 0.0}, {-b, turn_rate}, {-b, -turn_rate}, {b, turn_rate}, {b, -turn_rate}};
  {
    const auto all = points;
    std::erase_if(points, [&](sim::Vec2 p) { return std::fabs(p.x) < half_l && std::fabs(p.y) < half_w; });
    if (points.size() < all.size())
      for (const auto& o : escapes)
        if (safe(o, 0.0)) return o;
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
      count += std::fabs(cs * dx + sn * dy) < half_l && std::fabs(-sn * dx + cs * dy) < half_w;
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

sim::VelocityCommand Planner::MakeRoom(const sim::EpisodeState& state) const {
  const ExecParams& x = setup_->config.exec;
  const sim::RobotParams& robot = setup_->model.robot;
  const double half_l = robot.length_m / 2, half_w = robot.width_m / 2;
  const auto points = ScanPoints(state.scan);
  // The room around the footprint at pose q (robot frame): the distance from it to the
  // nearest scan point.
  auto room = [&](const sim::Pose2& q) {
    const double cs = std::cos(q.theta), sn = std::sin(q.theta);
    double nearest = INFINITY;
    for (const sim::Vec2 p : points) {
      const double dx = p.x - q.x, dy = p.y - q.y;
      const double ox = std::max(0.0, std::fabs(cs * dx + sn * dy) - half_l), oy = std::max(0.0, std::fabs(-sn * dx + cs * dy) - half_w);
      nearest = std::min(nearest, std::hypot(ox, oy));
    }
    return nearest;
  };
  // Driving along the heading beside a wall gains no room; an arc away from it does.
  const double b = x.backoff_speed_mps, w = x.recovery_turn_rps;
  const sim::VelocityCommand* best = nullptr;
  double most = -1.0;
  const sim::VelocityCommand moves[] = {{b, 0.0},       {-b, 0.0},      {b, 0.25 * w}, {b, -0.25 * w}, {-b, 0.25 * w},
                                        {-b, -0.25 * w}, {b, 0.5 * w},   {b, -0.5 * w}, {-b, 0.5 * w},  {-b, -0.5 * w}};
  for (const auto& m : moves) {
    const sim::VelocityCommand g = GuardAmong(points, m);
    if (g.v_mps != m.v_mps || g.omega_rps != m.omega_rps) continue;  // not safe
    const double dt = x.safety_horizon_s, phi = 0.5 * m.omega_rps * dt;
    const double r = room({m.v_mps * std::cos(phi) * dt, m.v_mps * std::sin(phi) * dt, m.omega_rps * dt});
    if (r > most + 1e-9) {
      most = r;
      best = &m;
    }
  }
  if (best) return *best;
  // Nothing safe: whatever the safety layer makes of moving toward the side with more room.
  double front = INFINITY, back = INFINITY;
  for (const sim::Vec2 p : points) (p.x >= 0 ? front : back) = std::min(p.x >= 0 ? front : back, sim::Norm(p));
  return GuardAmong(points, {front >= back ? b : -b, 0.0});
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
  // A plan the safety layer kept stopping ran the robot too near something to follow it (into
  // a corner, say, facing the wall): first make room, then plan again.
  if (now < guard.make_room_until_s) return MakeRoom(state);

  if (plan.path.empty()) {
    // No plan: look around for a way by turning in place; where the robot is too near something
    // to turn, first move along its heading toward the side with more room.
    const sim::VelocityCommand turn{0.0, x.recovery_turn_rps};
    const sim::VelocityCommand g = Guard(state, turn);
    if (g.v_mps == turn.v_mps && g.omega_rps == turn.omega_rps) return g;
    return MakeRoom(state);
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
        avoid.GiveUp(plan.goal, now, x.blacklist_s, x.blacklist_radius_m, x.blacklist_doublings);
        guard.blocked_count = 0;
      }
      plan.path.clear();
      plan.local_plan.clear();
      guard.since_s = -1.0;
      guard.make_room_until_s = now + x.backoff_time_s;
      clock.next_s = std::max(clock.next_s, guard.make_room_until_s);
    }
  } else {
    guard.since_s = -1.0;
  }
  return guarded;
}

}  // namespace mldm::planner
