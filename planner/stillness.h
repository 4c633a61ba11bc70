/// @file
/// Freezes: the longest time the robot stood still, within radius_m of one spot, while its
/// planner still had frontiers on its map (the global IRM's). A planner that stands still for
/// more than a minute with work left has frozen (docs/PLANNER.md, "Robustness"); the
/// conformance test and evaluate look for it. Measured on the true pose, every tick.
#pragma once

#include "planner/episode_runner.h"
#include "planner/planner.h"

namespace mldm::planner {

class StillnessMonitor final : public TickObserver {
 public:
  explicit StillnessMonitor(const Planner& planner, double radius_m = 0.3) : planner_(planner), radius_m_(radius_m) {}

  void AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult& tick) override;

  double longest_s() const { return longest_s_; }       // the longest still stretch so far
  double longest_from_s() const { return from_s_; }     // when it began
  sim::Vec2 longest_at() const { return at_; }          // where the robot stood

 private:
  const Planner& planner_;
  double radius_m_;
  bool started_ = false;
  sim::Vec2 ref_;        ///< the spot of the current still stretch,
  double since_s_ = 0;   ///< since then
  double longest_s_ = 0.0, from_s_ = 0.0;
  sim::Vec2 at_;
};

}  // namespace mldm::planner
