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
  // Per step k = 1..N of the last rollout: the clearance and its gradient (Gauss-Newton's rows
  // reuse them rather than interpolate the field again).
  std::vector<double> clear_c, clear_gx, clear_gy;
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
      pb.clear_c[k] = c;
      pb.clear_gx[k] = cgx;
      pb.clear_gy[k] = cgy;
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

// Gauss-Newton with Levenberg-Marquardt damping (docs/PLANNER.md, "Kinodynamic planner"). Every
// term of the objective is a weight times a square, so it is a sum of squared residuals r(u),
// and J^T J of the residuals' Jacobian is a good model of its curvature: a tracking problem of
// this size converges in a few steps, against dozens of evaluations for a quasi-Newton method.
// The bounds are kept by projection: a variable at a bound whose gradient points out of the box
// is held there for the step, and every step is clamped into the box.
class GaussNewton {
 public:
  GaussNewton(Problem& pb, const std::vector<double>& lo, const std::vector<double>& hi)
      : pb_(pb), lo_(lo), hi_(hi), N_(pb.p->steps), n_(2 * pb.p->steps) {
    for (std::vector<double>* d : {&xv_, &xw_, &yv_, &yw_, &cv_, &cw_, &ax_, &bx_}) d->resize(static_cast<std::size_t>(N_));
    h_.resize(static_cast<std::size_t>(n_) * n_);
    g_.resize(static_cast<std::size_t>(n_));
  }

  // Minimizes from u; returns whether the relative decrease fell below ftol_rel (converged).
  bool Solve(std::vector<double>& u) {
    const KinoParams& p = *pb_.p;
    double cost = Objective(static_cast<unsigned>(n_), u.data(), nullptr, &pb_);
    double lambda = 1e-4;
    std::vector<double> trial(static_cast<std::size_t>(n_)), step(static_cast<std::size_t>(n_));
    std::vector<char> held(static_cast<std::size_t>(n_));
    while (pb_.evaluations < p.max_evaluations) {
      Normal(u);  // J^T J and J^T r at u (the rollout Objective left in pb_ is u's)
      for (int i = 0; i < n_; ++i) {
        const std::size_t k = static_cast<std::size_t>(i);
        held[k] = (u[k] <= lo_[k] && g_[k] > 0.0) || (u[k] >= hi_[k] && g_[k] < 0.0);
      }
      bool improved = false;
      double next = cost;
      while (pb_.evaluations < p.max_evaluations && lambda < 1e10) {
        if (!DampedStep(held, lambda, step)) {
          lambda *= 10.0;
          continue;
        }
        for (std::size_t k = 0; k < trial.size(); ++k) trial[k] = std::clamp(u[k] + step[k], lo_[k], hi_[k]);
        next = Objective(static_cast<unsigned>(n_), trial.data(), nullptr, &pb_);
        if (next < cost) {
          improved = true;
          break;
        }
        lambda *= 10.0;
      }
      if (!improved) {
        Objective(static_cast<unsigned>(n_), u.data(), nullptr, &pb_);  // leave the rollout at u
        return lambda >= 1e10;  // no step decreases the cost: a minimum to the damping's resolution
      }
      u = trial;
      // A small decrease ends the solve only if the step was close to a full Gauss-Newton step:
      // after rejections the damping shortens the steps, and a short step decreases little far
      // from the minimum too.
      const bool converged = cost - next <= p.ftol_rel * std::fabs(cost) && lambda <= 1e-3;
      cost = next;
      lambda = std::max(lambda * 0.2, 1e-9);
      if (converged) return true;
    }
    return false;
  }

 private:
  // Adds weight * row row^T to H and weight * residual * row to g, over the row's first `len`
  // entries of each half (position rows depend on the controls before their step only).
  void AddPositionRow(double weight, double residual, const double* dv, const double* dw, int len) {
    const std::size_t n = static_cast<std::size_t>(n_);
    double* const h = h_.data();
    for (int a = 0; a < len; ++a) {
      const double wa = weight * dv[a], wwa = weight * dw[a];
      g_[static_cast<std::size_t>(a)] += residual * wa;
      g_[static_cast<std::size_t>(N_ + a)] += residual * wwa;
      double* const row_v = h + static_cast<std::size_t>(a) * n;         // row a: v_a with everything after it
      double* const row_w = h + static_cast<std::size_t>(N_ + a) * n;    // row N + a: w_a with w_b, b >= a
      for (int b = 0; b < len; ++b) row_v[N_ + b] += wa * dw[b];
      for (int b = a; b < len; ++b) {  // the symmetric blocks: their upper triangles only
        row_v[b] += wa * dv[b];
        row_w[N_ + b] += wwa * dw[b];
      }
    }
  }
  // The same for a row with two entries, +1 at i and -1 at i - 1 (i - 1 < first: none).
  void AddDifferenceRow(double weight, double residual, int i, int first) {
    g_[static_cast<std::size_t>(i)] += weight * residual;
    h_[Index(i, i)] += weight;
    if (i > first) {
      g_[static_cast<std::size_t>(i - 1)] -= weight * residual;
      h_[Index(i - 1, i - 1)] += weight;
      h_[Index(i - 1, i)] -= weight;
    }
  }
  // H's upper triangle, row-major: (a, b) with a <= b.
  std::size_t Index(int a, int b) const { return static_cast<std::size_t>(a) * n_ + b; }

  void Normal(const std::vector<double>& u) {
    const KinoParams& p = *pb_.p;
    const double dt = p.dt_s;
    std::fill(h_.begin(), h_.end(), 0.0);
    std::fill(g_.begin(), g_.end(), 0.0);
    const double* v = u.data();
    const double* w = u.data() + N_;
    // d x_k / d v_j = cos(phi_j) dt and d y_k / d v_j = sin(phi_j) dt for j < k; through the
    // heading, d x_k / d w_j = dt (A_j / 2 + sum_{j<i<k} A_i) with A_i = -v_i sin(phi_i) dt,
    // and likewise for y with B_i = v_i cos(phi_i) dt.
    std::vector<double>& ax = ax_;
    std::vector<double>& bx = bx_;
    std::vector<double>&xv = xv_, &xw = xw_, &yv = yv_, &yw = yw_, &cv = cv_, &cw = cw_;
    for (int i = 0; i < N_; ++i) {
      ax[static_cast<std::size_t>(i)] = -v[i] * pb_.sin_phi[static_cast<std::size_t>(i)] * dt;
      bx[static_cast<std::size_t>(i)] = v[i] * pb_.cos_phi[static_cast<std::size_t>(i)] * dt;
    }
    for (int j = 0; j < N_; ++j) {  // the same for every k > j
      const std::size_t q = static_cast<std::size_t>(j);
      xv[q] = pb_.cos_phi[q] * dt;
      yv[q] = pb_.sin_phi[q] * dt;
    }
    for (int k = 1; k <= N_; ++k) {
      double tail_a = 0.0, tail_b = 0.0;  // sums of A_i, B_i over j < i < k
      for (int j = k - 1; j >= 0; --j) {
        const std::size_t q = static_cast<std::size_t>(j);
        xw[q] = dt * (0.5 * ax[q] + tail_a);
        yw[q] = dt * (0.5 * bx[q] + tail_b);
        tail_a += ax[q];
        tail_b += bx[q];
      }
      const double ex = pb_.x[static_cast<std::size_t>(k)] - pb_.ref[static_cast<std::size_t>(k)].x;
      const double ey = pb_.y[static_cast<std::size_t>(k)] - pb_.ref[static_cast<std::size_t>(k)].y;
      AddPositionRow(p.w_track, ex, xv.data(), xw.data(), k);
      AddPositionRow(p.w_track, ey, yv.data(), yw.data(), k);
      if (pb_.costs) {
        const std::size_t at = static_cast<std::size_t>(k);
        const double c = pb_.clear_c[at], cgx = pb_.clear_gx[at], cgy = pb_.clear_gy[at];  // the rollout's, at u
        if (c < p.safe_clearance_m) {
          // Residual safe - c, its row -(cgx d x_k + cgy d y_k).
          for (int j = 0; j < k; ++j) {
            const std::size_t q = static_cast<std::size_t>(j);
            cv[q] = -(cgx * xv[q] + cgy * yv[q]);
            cw[q] = -(cgx * xw[q] + cgy * yw[q]);
          }
          AddPositionRow(p.w_clearance, p.safe_clearance_m - c, cv.data(), cw.data(), k);
        }
      }
    }
    const double dv_max = pb_.robot->max_accel_mps2 * dt, dw_max = pb_.robot->max_turn_accel_rps2 * dt;
    for (int k = 0; k < N_; ++k) {
      const double dv = v[k] - (k == 0 ? pb_.v0 : v[k - 1]), dw = w[k] - (k == 0 ? pb_.w0 : w[k - 1]);
      AddDifferenceRow(p.w_smooth_v, dv, k, 0);
      AddDifferenceRow(p.w_smooth_w, dw, N_ + k, N_);
      if (pb_.penalize_limits) {
        // The penalty's residual is the excess over the limit, its row that of the change while
        // the limit is exceeded.
        if (std::fabs(dv) > dv_max) AddDifferenceRow(p.w_accel_penalty, dv - std::copysign(dv_max, dv), k, 0);
        if (std::fabs(dw) > dw_max) AddDifferenceRow(p.w_accel_penalty, dw - std::copysign(dw_max, dw), N_ + k, N_);
      }
    }
  }

  // Solves (H + lambda diag(H) + lambda I) step = -g over the free variables (held ones get 0)
  // by Cholesky; false if the damped matrix is not positive definite.
  bool DampedStep(const std::vector<char>& held, double lambda, std::vector<double>& step) {
    const int n = n_;
    const std::size_t sn = static_cast<std::size_t>(n);
    chol_.resize(sn * sn);
    double* const l = chol_.data();  // lower triangle, row-major
    const double* const h = h_.data();
    const char* const fixed = held.data();
    double* const x = step.data();
    for (int a = 0; a < n; ++a)
      for (int b = a; b < n; ++b) {
        const bool free = !fixed[a] && !fixed[b];
        double v = free ? h[static_cast<std::size_t>(a) * sn + b] : 0.0;
        if (a == b) v = free ? v * (1.0 + lambda) + lambda : 1.0;
        l[static_cast<std::size_t>(b) * sn + a] = v;
      }
    for (int j = 0; j < n; ++j) {
      double* const lj = l + static_cast<std::size_t>(j) * sn;
      double d = lj[j];
      for (int k = 0; k < j; ++k) d -= lj[k] * lj[k];
      if (!(d > 0.0)) return false;
      d = std::sqrt(d);
      lj[j] = d;
      for (int i = j + 1; i < n; ++i) {
        double* const li = l + static_cast<std::size_t>(i) * sn;
        double v = li[j];
        for (int k = 0; k < j; ++k) v -= li[k] * lj[k];
        li[j] = v / d;
      }
    }
    for (int i = 0; i < n; ++i) {
      const double* const li = l + static_cast<std::size_t>(i) * sn;
      double v = fixed[i] ? 0.0 : -g_[static_cast<std::size_t>(i)];
      for (int k = 0; k < i; ++k) v -= li[k] * x[k];
      x[i] = v / li[i];
    }
    for (int i = n - 1; i >= 0; --i) {
      double v = x[i];
      for (int k = i + 1; k < n; ++k) v -= l[static_cast<std::size_t>(k) * sn + i] * x[k];
      x[i] = v / l[static_cast<std::size_t>(i) * sn + i];
    }
    for (int i = 0; i < n; ++i)
      if (fixed[i]) x[i] = 0.0;
    return true;
  }

  Problem& pb_;
  const std::vector<double>& lo_;
  const std::vector<double>& hi_;
  const int N_, n_;
  std::vector<double> h_, g_, chol_;
  std::vector<double> xv_, xw_, yv_, yw_, cv_, cw_, ax_, bx_;  // rows of one step, and A_i, B_i
};

}  // namespace

namespace {
Problem MakeProblem(const KinoParams& p, const sim::RobotParams& robot, const sim::Pose2& start, double v0, double w0,
                    const std::vector<sim::Vec2>& path, const CostGrid* costs) {
  const int N = p.steps;
  Problem pb{&p, &robot, start, v0, w0, {}, costs, 0, std::vector<double>(N + 1), std::vector<double>(N + 1),
             std::vector<double>(N + 1), {}, {}, {}, {}, p.algorithm == "lbfgs" || p.algorithm == "gauss_newton",
             std::vector<double>(N + 1), std::vector<double>(N + 1), std::vector<double>(N + 1)};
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

  bool converged = false;
  if (p.algorithm == "gauss_newton") {
    converged = GaussNewton(pb, lo, hi).Solve(u);
  } else {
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
    converged = nlopt_optimize(opt, u.data(), &best) > 0;
    nlopt_destroy(opt);
  }

  KinoResult r;
  r.converged = converged;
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
