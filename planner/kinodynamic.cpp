#include "planner/kinodynamic.h"

#include <algorithm>
#include <cmath>

#include <nlopt.h>

namespace mldm::planner {

sim::Vec2 PointAlong(const std::vector<sim::Vec2>& path, double s) {
  if (path.empty()) return {};
  if (s <= 0.0) return path.front();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = sim::Norm(path[i] - path[i - 1]);
    if (s <= len && len > 0.0) return path[i - 1] + (path[i] - path[i - 1]) * (s / len);
    s -= len;
  }
  return path.back();
}

double PathLength(const std::vector<sim::Vec2>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += sim::Norm(path[i] - path[i - 1]);
  return l;
}

namespace {

struct Problem {
  const KinoParams* p;
  const sim::RobotParams* robot;
  sim::Pose2 start;
  double v0, w0;
  std::vector<sim::Vec2> ref;  // N + 1
  const CostGrid* costs;
  int evaluations = 0;
  // Scratch for the rollout.
  std::vector<double> x, y, th;
  std::vector<double> gx, gy;   // d cost / d position, direct terms
  std::vector<double> cos_phi, sin_phi;  // of each step's mid-point heading, for the gradient
  bool penalize_limits = false;  // lbfgs: the acceleration limits as penalties
};

// Clearance and its gradient by bilinear interpolation of the cost grid's distance field.
double Clearance(const CostGrid& c, double px, double py, double& gx, double& gy) {
  const sim::GridSpec& g = c.grid();
  const double fx = (px - g.origin.x) / g.resolution_m - 0.5, fy = (py - g.origin.y) / g.resolution_m - 0.5;
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  const double tx = fx - ix, ty = fy - iy;
  // A cell's centre lies in that cell, so ClearanceAt(Center(x, y)) is the cell's own value.
  const bool empty = g.nx <= 0 || g.ny <= 0;
  auto at = [&](int x, int y) -> double {
    x = std::clamp(x, 0, g.nx - 1);
    y = std::clamp(y, 0, g.ny - 1);
    return std::min(empty ? c.ClearanceAt(g.Center(x, y)) : c.Clearance(x, y), 50.0f);
  };
  const double c00 = at(ix, iy), c10 = at(ix + 1, iy), c01 = at(ix, iy + 1), c11 = at(ix + 1, iy + 1);
  gx = ((1 - ty) * (c10 - c00) + ty * (c11 - c01)) / g.resolution_m;
  gy = ((1 - tx) * (c01 - c00) + tx * (c11 - c10)) / g.resolution_m;
  return (1 - ty) * ((1 - tx) * c00 + tx * c10) + ty * ((1 - tx) * c01 + tx * c11);
}

// Objective with its gradient by reverse-mode differentiation through the rollout.
double Objective(unsigned n, const double* u, double* grad, void* data) {
  auto& pb = *static_cast<Problem*>(data);
  const KinoParams& p = *pb.p;
  const int N = p.steps;
  const double dt = p.dt_s;
  ++pb.evaluations;
  const double* v = u;
  const double* w = u + N;
  pb.x[0] = pb.start.x;
  pb.y[0] = pb.start.y;
  pb.th[0] = pb.start.theta;
  pb.cos_phi.resize(static_cast<std::size_t>(N));
  pb.sin_phi.resize(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const double phi = pb.th[k] + 0.5 * w[k] * dt;
    const double c = std::cos(phi), s = std::sin(phi);
    pb.cos_phi[static_cast<std::size_t>(k)] = c;
    pb.sin_phi[static_cast<std::size_t>(k)] = s;
    pb.x[k + 1] = pb.x[k] + v[k] * c * dt;
    pb.y[k + 1] = pb.y[k] + v[k] * s * dt;
    pb.th[k + 1] = pb.th[k] + w[k] * dt;
  }
  double cost = 0.0;
  std::vector<double>& gx = pb.gx;
  std::vector<double>& gy = pb.gy;
  gx.assign(static_cast<std::size_t>(N + 1), 0.0);
  gy.assign(static_cast<std::size_t>(N + 1), 0.0);
  for (int k = 1; k <= N; ++k) {
    const double ex = pb.x[k] - pb.ref[k].x, ey = pb.y[k] - pb.ref[k].y;
    cost += p.w_track * (ex * ex + ey * ey);
    gx[k] += 2 * p.w_track * ex;
    gy[k] += 2 * p.w_track * ey;
    if (pb.costs) {
      double cgx, cgy;
      const double c = Clearance(*pb.costs, pb.x[k], pb.y[k], cgx, cgy);
      if (c < p.safe_clearance_m) {
        const double d = p.safe_clearance_m - c;
        cost += p.w_clearance * d * d;
        gx[k] += -2 * p.w_clearance * d * cgx;
        gy[k] += -2 * p.w_clearance * d * cgy;
      }
    }
  }
  const bool penalize_limits = pb.penalize_limits;
  const double dv_max = pb.robot->max_accel_mps2 * dt, dw_max = pb.robot->max_turn_accel_rps2 * dt;
  auto excess = [](double d, double limit) { return std::max(0.0, std::fabs(d) - limit) * (d < 0 ? -1.0 : 1.0); };
  for (int k = 0; k < N; ++k) {
    const double dv = v[k] - (k == 0 ? pb.v0 : v[k - 1]), dw = w[k] - (k == 0 ? pb.w0 : w[k - 1]);
    cost += p.w_smooth_v * dv * dv + p.w_smooth_w * dw * dw;
    if (penalize_limits) {
      const double ev = excess(dv, dv_max), ew = excess(dw, dw_max);
      cost += p.w_accel_penalty * (ev * ev + ew * ew);
    }
  }
  if (grad) {
    std::fill(grad, grad + n, 0.0);
    double ax = 0.0, ay = 0.0, ath = 0.0;  // adjoint of state k + 1
    for (int k = N - 1; k >= 0; --k) {
      ax += gx[k + 1];
      ay += gy[k + 1];
      const double c = pb.cos_phi[static_cast<std::size_t>(k)], s = pb.sin_phi[static_cast<std::size_t>(k)];
      grad[k] += (ax * c + ay * s) * dt;
      const double dphi = (-ax * s + ay * c) * v[k] * dt;
      grad[N + k] += ath * dt + 0.5 * dt * dphi;
      ath += dphi;  // theta_k feeds phi_k and theta_{k+1}
    }
    for (int k = 0; k < N; ++k) {
      const double dv = v[k] - (k == 0 ? pb.v0 : v[k - 1]), dw = w[k] - (k == 0 ? pb.w0 : w[k - 1]);
      double gv = 2 * p.w_smooth_v * dv, gw = 2 * p.w_smooth_w * dw;
      if (penalize_limits) {
        gv += 2 * p.w_accel_penalty * excess(dv, dv_max);
        gw += 2 * p.w_accel_penalty * excess(dw, dw_max);
      }
      grad[k] += gv;
      grad[N + k] += gw;
      if (k > 0) {
        grad[k - 1] -= gv;
        grad[N + k - 1] -= gw;
      }
    }
  }
  return cost;
}

// The acceleration limits as linear inequalities c(u) <= 0: for each step, the change in
// speed and in turn rate from the previous step, both signs.
void AccelerationLimits(unsigned m, double* result, unsigned n, const double* u, double* grad, void* data) {
  const auto& pb = *static_cast<const Problem*>(data);
  const int N = pb.p->steps;
  const double dv_max = pb.robot->max_accel_mps2 * pb.p->dt_s, dw_max = pb.robot->max_turn_accel_rps2 * pb.p->dt_s;
  if (grad) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
  for (int k = 0; k < N; ++k) {
    const double dv = u[k] - (k == 0 ? pb.v0 : u[k - 1]);
    const double dw = u[N + k] - (k == 0 ? pb.w0 : u[N + k - 1]);
    const int r = 4 * k;
    result[r + 0] = dv - dv_max;
    result[r + 1] = -dv - dv_max;
    result[r + 2] = dw - dw_max;
    result[r + 3] = -dw - dw_max;
    if (grad) {
      auto g = [&](int row, int col, double val) { grad[static_cast<std::size_t>(row) * n + col] = val; };
      g(r + 0, k, 1.0);
      g(r + 1, k, -1.0);
      g(r + 2, N + k, 1.0);
      g(r + 3, N + k, -1.0);
      if (k > 0) {
        g(r + 0, k - 1, -1.0);
        g(r + 1, k - 1, 1.0);
        g(r + 2, N + k - 1, -1.0);
        g(r + 3, N + k - 1, 1.0);
      }
    }
  }
}

}  // namespace

namespace {
Problem MakeProblem(const KinoParams& p, const sim::RobotParams& robot, const sim::Pose2& start, double v0, double w0,
                    const std::vector<sim::Vec2>& path, const CostGrid* costs) {
  const int N = p.steps;
  Problem pb{&p, &robot, start, v0, w0, {}, costs, 0, std::vector<double>(N + 1), std::vector<double>(N + 1),
             std::vector<double>(N + 1), {}, {}, {}, {}, p.algorithm == "lbfgs"};
  pb.ref.resize(N + 1);
  // The reference moves along x_A* from the path's start (the robot), its speed ramping from the
  // current speed to the reference speed at the acceleration limit: a straight path is then
  // followed exactly, and the discrepancy measures what the geometry demands.
  double s = 0.0, speed = std::clamp(std::fabs(v0), 0.0, p.ref_speed_mps);
  pb.ref[0] = PointAlong(path, 0.0);
  for (int k = 1; k <= N; ++k) {
    const double next = std::min(p.ref_speed_mps, speed + robot.max_accel_mps2 * p.dt_s);
    s += 0.5 * (speed + next) * p.dt_s;
    speed = next;
    pb.ref[k] = PointAlong(path, s);
  }
  return pb;
}
}  // namespace

double KinoObjective(const KinoParams& p, const sim::RobotParams& robot, const sim::Pose2& start, double v0, double w0,
                     const std::vector<sim::Vec2>& path, const CostGrid* costs, const std::vector<double>& u,
                     std::vector<double>* grad) {
  Problem pb = MakeProblem(p, robot, start, v0, w0, path, costs);
  if (grad) grad->assign(u.size(), 0.0);
  return Objective(static_cast<unsigned>(u.size()), u.data(), grad ? grad->data() : nullptr, &pb);
}

KinoResult PlanKinodynamic(const KinoParams& p, const sim::RobotParams& robot, const sim::Pose2& start, double v0,
                           double w0, const std::vector<sim::Vec2>& path, const CostGrid* costs, const KinoResult* warm) {
  const int N = p.steps;
  Problem pb = MakeProblem(p, robot, start, v0, w0, path, costs);

  const unsigned n = static_cast<unsigned>(2 * N);
  std::vector<double> u(n), lo(n), hi(n);
  for (int k = 0; k < N; ++k) {
    lo[k] = std::max(-robot.max_speed_mps, p.min_speed_mps);
    hi[k] = robot.max_speed_mps;
    lo[N + k] = -robot.max_turn_rate_rps;
    hi[N + k] = robot.max_turn_rate_rps;
  }
  // Initial guess: the previous solution shifted by one step; otherwise a rollout of a simple
  // tracking law (turn toward the reference point, slow down when facing away), which starts
  // the optimizer in the right basin (it would otherwise keep a turn the robot is already in).
  if (warm && static_cast<int>(warm->controls.size()) == N) {
    for (int k = 0; k < N; ++k) {
      const auto& c = warm->controls[std::min(k + 1, N - 1)];
      u[k] = c.v_mps;
      u[N + k] = c.omega_rps;
    }
  } else {
    sim::Pose2 q = start;
    double pv = v0, pw = w0;
    for (int k = 0; k < N; ++k) {
      const sim::Vec2 to = pb.ref[k + 1] - q.position();
      const double err = sim::WrapAngle(std::atan2(to.y, to.x) - q.theta);
      const double w_want = std::clamp(2.0 * err / p.dt_s, -robot.max_turn_rate_rps, robot.max_turn_rate_rps);
      const double v_want = std::max(0.0, std::cos(err)) * sim::Norm(to) / p.dt_s;
      const double dv = robot.max_accel_mps2 * p.dt_s, dw = robot.max_turn_accel_rps2 * p.dt_s;
      u[k] = std::clamp(std::clamp(v_want, pv - dv, pv + dv), lo[k], hi[k]);
      u[N + k] = std::clamp(std::clamp(w_want, pw - dw, pw + dw), lo[N + k], hi[N + k]);
      pv = u[k];
      pw = u[N + k];
      const double phi = q.theta + 0.5 * pw * p.dt_s;
      q = {q.x + pv * std::cos(phi) * p.dt_s, q.y + pv * std::sin(phi) * p.dt_s, q.theta + pw * p.dt_s};
    }
  }
  for (int k = 0; k < N; ++k) {
    u[k] = std::clamp(u[k], lo[k], hi[k]);
    u[N + k] = std::clamp(u[N + k], lo[N + k], hi[N + k]);
  }
  // A warm start may violate the acceleration limits from the new (v0, w0); project it.
  {
    double prev_v = v0, prev_w = w0;
    for (int k = 0; k < N; ++k) {
      const double dv = robot.max_accel_mps2 * p.dt_s, dw = robot.max_turn_accel_rps2 * p.dt_s;
      u[k] = std::clamp(u[k], prev_v - dv, prev_v + dv);
      u[N + k] = std::clamp(u[N + k], prev_w - dw, prev_w + dw);
      prev_v = u[k];
      prev_w = u[N + k];
    }
  }

  const nlopt_algorithm algorithm = p.algorithm == "lbfgs"   ? NLOPT_LD_LBFGS
                                    : p.algorithm == "ccsaq" ? NLOPT_LD_CCSAQ
                                                             : NLOPT_LD_SLSQP;
  nlopt_opt opt = nlopt_create(algorithm, n);
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, Objective, &pb);
  std::vector<double> tol(4 * N, 1e-9);
  if (algorithm != NLOPT_LD_LBFGS) nlopt_add_inequality_mconstraint(opt, 4 * N, AccelerationLimits, &pb, tol.data());
  nlopt_set_maxeval(opt, p.max_evaluations);
  nlopt_set_ftol_rel(opt, p.ftol_rel);
  double best = 0.0;
  const nlopt_result status = nlopt_optimize(opt, u.data(), &best);
  nlopt_destroy(opt);

  KinoResult r;
  r.converged = status > 0;
  r.evaluations = pb.evaluations;
  // Whatever NLopt returned, the controls handed on must respect every limit.
  double prev_v = v0, prev_w = w0;
  for (int k = 0; k < N; ++k) {
    const double dv = robot.max_accel_mps2 * p.dt_s, dw = robot.max_turn_accel_rps2 * p.dt_s;
    const double v = std::clamp(std::clamp(u[k], prev_v - dv, prev_v + dv), lo[k], hi[k]);
    const double w = std::clamp(std::clamp(u[N + k], prev_w - dw, prev_w + dw), lo[N + k], hi[N + k]);
    u[k] = v;
    u[N + k] = w;
    r.controls.push_back({v, w});
    prev_v = v;
    prev_w = w;
  }
  r.cost = Objective(n, u.data(), nullptr, &pb);
  for (int k = 0; k <= N; ++k) r.states.push_back({pb.x[k], pb.y[k], pb.th[k]});
  r.reference = pb.ref;
  for (int k = 1; k <= N; ++k) r.discrepancy_m += sim::Norm(r.reference[k] - r.states[k].position());
  return r;
}

}  // namespace mldm::planner
