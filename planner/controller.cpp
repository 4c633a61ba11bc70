#include "planner/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mldm::planner {

using sim::Vec2;

std::vector<Vec2> ScanPoints(const std::vector<float>& scan) {
  const int n = static_cast<int>(scan.size());
  std::vector<Vec2> pts(scan.size());
  const std::vector<Vec2>& units = sim::World::BeamUnitVectors(n);
  for (int i = 0; i < n; ++i) {
    const double r = scan[static_cast<std::size_t>(i)];
    pts[static_cast<std::size_t>(i)] = {r * units[static_cast<std::size_t>(i)].x, r * units[static_cast<std::size_t>(i)].y};
  }
  return pts;
}

double FreeDistanceAlong(const std::vector<Vec2>& points, double heading_rel, double half_width_m, double max_m) {
  double free = max_m;
  const double c = std::cos(heading_rel), s = std::sin(heading_rel);
  for (const Vec2 p : points) {
    const double along = c * p.x + s * p.y, across = -s * p.x + c * p.y;
    if (along > 0.0 && std::fabs(across) <= half_width_m) free = std::min(free, along);
  }
  return free;
}

WanderController::WanderController(std::uint64_t seed, const sim::RobotParams& robot, Params p)
    : rng_(seed, "wander"), robot_(robot), p_(p) {}

void WanderController::ChooseHeading(const sim::EpisodeState& state, const std::vector<Vec2>& points) {
  const double hw = robot_.width_m / 2 + p_.margin_m;
  std::vector<double> weight(static_cast<std::size_t>(p_.candidates));
  double total = 0.0;
  for (int k = 0; k < p_.candidates; ++k) {
    const double rel = sim::World::BeamAngle(k, p_.candidates);
    const double free = FreeDistanceAlong(points, rel, hw, p_.lookahead_m);
    if (free < p_.replan_free_m) continue;
    // Open, roughly ahead and leading somewhere new is best.
    const double a = state.estimated_pose.theta + rel;
    const double probe = std::min(free, p_.lookahead_m) - 1.0;
    const Vec2 there = state.estimated_pose.position() + Vec2{std::cos(a), std::sin(a)} * probe;
    const auto it = visits_.find({static_cast<int>(std::floor(there.x / p_.memory_cell_m)),
                                  static_cast<int>(std::floor(there.y / p_.memory_cell_m))});
    const double seen = it == visits_.end() ? 0.0 : it->second;
    const double novelty = 1.0 / (1.0 + p_.novelty_weight * seen);
    const double w = free * free * (1.0 + p_.forward_bias * std::cos(rel)) * novelty;
    weight[static_cast<std::size_t>(k)] = w;
    total += w;
  }
  double rel = std::numbers::pi;  // nothing open: turn around
  if (total > 0.0) {
    double pick = rng_.Uniform() * total;
    for (int k = 0; k < p_.candidates; ++k) {
      pick -= weight[static_cast<std::size_t>(k)];
      if (pick <= 0.0 && weight[static_cast<std::size_t>(k)] > 0.0) {
        rel = sim::World::BeamAngle(k, p_.candidates);
        break;
      }
    }
  }
  goal_heading_ = sim::WrapAngle(state.estimated_pose.theta + rel);
  has_goal_ = true;
}

sim::VelocityCommand WanderController::Command(const sim::World&, const sim::EpisodeState& state, bool scanned) {
  if (!scanned) return last_;  // act at the LiDAR rate, like a real reactive layer
  const std::vector<Vec2> points = ScanPoints(state.scan);
  ++visits_[{static_cast<int>(std::floor(state.estimated_pose.x / p_.memory_cell_m)),
             static_cast<int>(std::floor(state.estimated_pose.y / p_.memory_cell_m))}];
  const double hw = robot_.width_m / 2 + p_.margin_m;
  double error = has_goal_ ? sim::WrapAngle(goal_heading_ - state.estimated_pose.theta) : 0.0;
  const double goal_free = has_goal_ ? FreeDistanceAlong(points, error, hw, p_.lookahead_m) : 0.0;
  if (!has_goal_ || goal_free < p_.replan_free_m) {
    ChooseHeading(state, points);
    error = sim::WrapAngle(goal_heading_ - state.estimated_pose.theta);
  }
  const double ahead = FreeDistanceAlong(points, 0.0, hw, p_.lookahead_m);
  double v = robot_.max_speed_mps * std::clamp((ahead - p_.stop_free_m) / (p_.slow_free_m - p_.stop_free_m), 0.0, 1.0);
  if (std::fabs(error) > p_.turn_in_place_rad) v = 0.0;
  const double w = std::clamp(p_.heading_gain * error, -robot_.max_turn_rate_rps, robot_.max_turn_rate_rps);
  last_ = {v, w};
  return last_;
}

WaypointController::WaypointController(std::vector<sim::Vec2> waypoints, const sim::RobotParams& robot, double reach_m)
    : waypoints_(std::move(waypoints)), robot_(robot), reach_m_(reach_m) {}

sim::VelocityCommand WaypointController::Command(const sim::World&, const sim::EpisodeState& state, bool) {
  const sim::Pose2& pose = state.estimated_pose;
  while (next_ < waypoints_.size() && sim::Norm(waypoints_[next_] - pose.position()) < reach_m_) ++next_;
  if (next_ >= waypoints_.size()) return {0.0, 0.0};
  const Vec2 to = waypoints_[next_] - pose.position();
  const double error = sim::WrapAngle(std::atan2(to.y, to.x) - pose.theta);
  const double dist = sim::Norm(to);
  double v = std::min(robot_.max_speed_mps, 0.8 * dist + 0.2) * std::max(0.0, std::cos(error));
  if (std::fabs(error) > 1.0) v = 0.0;
  const double w = std::clamp(2.0 * error, -robot_.max_turn_rate_rps, robot_.max_turn_rate_rps);
  return {v, w};
}

}  // namespace mldm::planner
