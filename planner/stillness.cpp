#include "planner/stillness.h"

#include "sim/world.h"

namespace mldm::planner {

void StillnessMonitor::AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult&) {
  const double now = state.time_s(world);
  const sim::Vec2 p = state.robot.pose.position();
  // Standing still counts only while there is work left: with no frontier, stopping is done.
  if (!started_ || sim::Norm(p - ref_) > radius_m_ || planner_.global_irm().alive_frontiers() == 0) {
    started_ = true;
    ref_ = p;
    since_s_ = now;
    return;
  }
  if (now - since_s_ > longest_s_) {
    longest_s_ = now - since_s_;
    from_s_ = since_s_;
    at_ = ref_;
  }
}

}  // namespace mldm::planner
