/// @file
/// The system under test: the hierarchical coverage planner with risk-aware meta-level decision
/// making (the paper, Sections III and IV), and its baselines HCP, NBV and HFE. One executor
/// runs them all: each planning cycle it updates the robot map's frontiers and the IRMs, asks
/// the planner kind's selector (planner/goal_selector.h, the kinds in planner/kinds/) for a
/// policy and goal, falls back to a whole-map route when there is none, turns the plan into x_A*
/// (A*) and x_kino (kinodynamic planner), and between cycles tracks x_A* with the kinodynamic
/// planner behind a safety layer, watched by the watchdogs. It sees only the robot's sensing,
/// never the ground truth.
///
/// The code of the executor is in three files: planner.cpp (cycles, activation, the log),
/// execution.cpp (tracking, the safety layer, stall recovery) and watchdogs.cpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "planner/controller.h"
#include "planner/graph_disturbance.h"
#include "planner/planner_config.h"
#include "planner/planner_state.h"
#include "planner/planning_cycle.h"
#include "planner/policy.h"
#include "planner/registry.h"

namespace mldm::planner {

class Planner final : public Controller {
 public:
  /// Throws sim::InputError when config.kind is not a registered kind.
  Planner(const PlannerConfig& config, const sim::World& world, std::uint64_t seed);
  std::string name() const override { return setup_->config.kind; }
  sim::VelocityCommand Command(const sim::World& world, const sim::EpisodeState& state, bool scanned) override;
  std::unique_ptr<Controller> Clone() const override { return std::make_unique<Planner>(*this); }

  const PlannerConfig& config() const { return setup_->config; }
  const PlannerState& state() const { return state_; }
  const RobotMap& map() const { return state_.map; }
  const GlobalIrm& global_irm() const { return state_.irm; }
  const Decision& last_decision() const { return state_.last; }
  PolicyKind active() const { return state_.plan.active; }
  int switches_local_to_global() const { return state_.plan.switches_l2g; }
  int switches_global_to_local() const { return state_.plan.switches_g2l; }
  /// Switches undone, by a switch back, within kUndoneWithin_s (planner_state.h).
  int switches_undone() const { return state_.plan.switches_undone; }
  int cycles() const { return state_.clock.count; }
  /// A stress tester's disturbance of the global IRM's updates, from now on (planner/graph_disturbance.h).
  void DisturbGraph(const GraphDisturbanceStep& step, double now_s) { state_.graph_disturbance.Schedule(step, now_s); }
  const GraphDisturbance& graph_disturbance() const { return state_.graph_disturbance; }
  void StartRecording() override;
  /// Recorded decisions keep the global IRM of their cycle too (the episode viewer's), from now on.
  void RecordIrmPerCycle(bool on);
  /// One "decision" record per cycle, and "overlay" records: the final global IRM (edges,
  /// breadcrumbs, frontiers) and the last plan (docs/FORMATS.md).
  std::vector<nlohmann::json> LogRecords() const override;

 private:
  /// What stays the same for the episode, shared read-only by copies.
  struct Setup {
    PlannerConfig config;
    RobotModel model;
  };

  void Cycle(const sim::World& world, const sim::EpisodeState& state);
  void Activate(PolicyKind kind, const PolicyEval& eval, double now);
  void Watchdog(const Decision& d, sim::Vec2 robot, double now);
  sim::VelocityCommand Track(const sim::World& world, const sim::EpisodeState& state);
  /// The last guard against what the map missed: the command's predicted footprint must stay
  /// clear of the current scan's points; otherwise turn in place, back off, or stop.
  sim::VelocityCommand Guard(const sim::EpisodeState& state, sim::VelocityCommand cmd) const;
  /// The same, on the scan's points in the robot's frame (ScanPoints), for callers that guard
  /// several motions against one scan.
  sim::VelocityCommand GuardAmong(std::vector<sim::Vec2> points, sim::VelocityCommand cmd) const;
  /// For a robot too near something to turn in place: the safe motion, driving or backing on an
  /// arc, that leaves the most room around the footprint.
  sim::VelocityCommand MakeRoom(const sim::EpisodeState& state) const;

  std::shared_ptr<const Setup> setup_;
  PlannerState state_;
};

}  // namespace mldm::planner
