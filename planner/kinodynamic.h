/// @file
/// The kinodynamic planner: the x_kino of the paper (Section III-B). Given the A* path x_A* as
/// a reference, it optimizes the robot's speed and turn-rate commands over a short horizon so
/// that the unicycle follows the reference under its speed, turn-rate and acceleration limits
/// and keeps clear of mapped obstacles. Solved with NLopt (L-BFGS by default) or by Gauss-Newton (docs/PLANNER.md says why).
#pragma once

#include <string>
#include <vector>

#include "planner/astar.h"
#include "sim/episode.h"

namespace mldm::planner {

struct KinoParams {
  int steps = 8;              ///< N: controls over the horizon
  double dt_s = 0.375;        ///< one control step; horizon N * dt = 3 s
  double ref_speed_mps = 0.9; ///< the reference advances along x_A* at this speed, reached from
                              ///< the current speed at the robot's acceleration limit
  double min_speed_mps = 0.0; ///< forward only: the planner turns in place rather than reverse
  double w_track = 1.0;       ///< per m2 of position error, per step
  double w_smooth_v = 0.5;    ///< per (m/s)2 of speed change between steps
  double w_smooth_w = 0.1;    ///< per (rad/s)2 of turn-rate change between steps
  double w_clearance = 20.0;  ///< per m2 of intrusion into the safety clearance
  double safe_clearance_m = 0.6;
  /// The solver: an NLopt algorithm, "lbfgs" (acceleration limits as penalties), "slsqp" (as exact
  /// linear constraints) or "ccsaq" (the same constraints, conservative convex approximations),
  /// or "gauss_newton" (ours: Levenberg-Marquardt on the objective's squares, bounds by
  /// projection, limits as penalties; docs/PLANNER.md says why it is not the default).
  std::string algorithm = "lbfgs";
  double w_accel_penalty = 200.0;  ///< gauss_newton and lbfgs: per (excess speed change)^2
  int max_evaluations = 80;
  double ftol_rel = 1e-3;
};

struct KinoResult {
  std::vector<sim::VelocityCommand> controls;  ///< N commands, each held for dt
  std::vector<sim::Pose2> states;              ///< N + 1 poses from the start (x_kino)
  std::vector<sim::Vec2> reference;            ///< N + 1 points of x_A* at the same times
  double discrepancy_m = 0.0;                  ///< D of Eq. 9: sum over i of |x_A*,i - x_kino,i|
  double cost = 0.0;
  int evaluations = 0;
  bool converged = false;                      ///< the solver reported success
};

/// The point at arc length s along a polyline (clamped to its ends).
sim::Vec2 PointAlong(const std::vector<sim::Vec2>& path, double s);
double PathLength(const std::vector<sim::Vec2>& path);

/// Plans from `start` with current wheel velocities (v0, w0) along `path`. `costs` (optional)
/// supplies the clearance field; `warm` (optional) a previous solution to start from.
KinoResult PlanKinodynamic(const KinoParams& params, const sim::RobotParams& robot, const sim::Pose2& start, double v0,
                           double w0, const std::vector<sim::Vec2>& path, const CostGrid* costs = nullptr,
                           const KinoResult* warm = nullptr);

/// The optimization's objective at controls u = (v_0..v_{N-1}, w_0..w_{N-1}) and its gradient
/// (exposed for the gradient check in the tests).
double KinoObjective(const KinoParams& params, const sim::RobotParams& robot, const sim::Pose2& start, double v0,
                     double w0, const std::vector<sim::Vec2>& path, const CostGrid* costs, const std::vector<double>& u,
                     std::vector<double>* grad);

}  // namespace mldm::planner
