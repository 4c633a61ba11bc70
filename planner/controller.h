/// @file
/// The interface between the robot and whatever drives it, and the two simple built-in drivers
/// used before the planner stack: a reactive wanderer and a waypoint follower. They see only
/// what the robot senses (the measured scan and the estimated pose), never the ground truth.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/episode.h"
#include "sim/rng.h"

namespace mldm::planner {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  /// Called after every physics tick; `scanned` tells whether state.scan is new.
  virtual sim::VelocityCommand Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) = 0;
  /// A deep copy, for snapshots of (state, controller) pairs.
  virtual std::unique_ptr<Controller> Clone() const = 0;
  /// Records for the episode log beyond the trajectory (decisions, overlays for render); only
  /// kept once StartRecording has been called.
  virtual void StartRecording() {}
  virtual std::vector<nlohmann::json> LogRecords() const { return {}; }
};

/// The scan's returns as points in the robot frame.
std::vector<sim::Vec2> ScanPoints(const std::vector<float>& scan);
/// How far a corridor of the given half width along `heading_rel` (robot frame) is free of scan
/// points, up to max_m: the distance the footprint could drive straight that way.
double FreeDistanceAlong(const std::vector<sim::Vec2>& points, double heading_rel, double half_width_m, double max_m);

/// Wander: keeps a goal heading while the way ahead is open; when it closes, picks a new
/// heading among the open ones at random, weighted by how far each is open and by how seldom
/// the robot has been where it leads (its own memory of estimated positions, 2 m cells).
/// Speed falls with the free distance ahead; it turns in place when the goal is far off.
class WanderController final : public Controller {
 public:
  struct Params {
    int candidates = 36;              ///< candidate headings, evenly spaced
    double margin_m = 0.25;           ///< added to the half width when checking clearance
    double lookahead_m = 8.0;         ///< free distance beyond this counts the same
    double replan_free_m = 2.5;       ///< choose a new heading when less is free ahead
    double slow_free_m = 3.0;         ///< full speed beyond this free distance
    double stop_free_m = 0.9;         ///< no forward motion below this
    double heading_gain = 1.8;        ///< turn-rate command per radian of heading error
    double turn_in_place_rad = 0.8;   ///< turn without driving when the error exceeds this
    double forward_bias = 0.6;        ///< preference for headings near the current one
    double memory_cell_m = 2.0;       ///< resolution of the visit memory
    double novelty_weight = 1.0;      ///< how strongly rarely visited places attract
  };
  WanderController(std::uint64_t seed, const sim::RobotParams& robot, Params p);
  WanderController(std::uint64_t seed, const sim::RobotParams& robot) : WanderController(seed, robot, Params()) {}
  std::string name() const override { return "wander"; }
  sim::VelocityCommand Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) override;
  std::unique_ptr<Controller> Clone() const override { return std::make_unique<WanderController>(*this); }

 private:
  void ChooseHeading(const sim::EpisodeState& state, const std::vector<sim::Vec2>& points);
  sim::Rng rng_;
  sim::RobotParams robot_;
  Params p_;
  double goal_heading_ = 0.0;  ///< world frame (estimated)
  bool has_goal_ = false;
  sim::VelocityCommand last_;
  std::map<std::pair<int, int>, int> visits_;  ///< ordered: iteration order never matters, but keep it stable
};

/// Follows waypoints in order by pure pursuit on the estimated pose; stops after the last.
/// No obstacle avoidance: the waypoints must be chosen free of obstacles.
class WaypointController final : public Controller {
 public:
  WaypointController(std::vector<sim::Vec2> waypoints, const sim::RobotParams& robot, double reach_m = 0.5);
  std::string name() const override { return "waypoints"; }
  sim::VelocityCommand Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) override;
  std::unique_ptr<Controller> Clone() const override { return std::make_unique<WaypointController>(*this); }
  std::size_t next_index() const { return next_; }

 private:
  std::vector<sim::Vec2> waypoints_;
  sim::RobotParams robot_;
  double reach_m_;
  std::size_t next_ = 0;
};

}  // namespace mldm::planner
