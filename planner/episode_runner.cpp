#include "planner/episode_runner.h"

#include <cmath>

namespace mldm::planner {

EpisodeRun RunEpisode(const sim::World& world, Controller& controller, std::uint64_t seed, double sim_seconds, bool record) {
  EpisodeRun run;
  sim::EpisodeState& s = run.final_state;
  s = sim::Reset(world, seed);
  const auto ticks = static_cast<std::int64_t>(std::llround(sim_seconds * world.params().tick_hz));
  if (record) {
    run.log.scenario_source = world.scenario().source;
    run.log.seed = seed;
    run.log.controller = controller.name();
    run.log.samples.push_back(sim::SampleOf(world, s));
    controller.StartRecording();
  }
  bool scanned = true;
  while (s.tick < ticks && s.alive) {
    const sim::VelocityCommand cmd = controller.Command(world, s, scanned);
    const sim::StepResult r = sim::Step(world, s, cmd);
    scanned = r.scanned;
    if (record && (r.scanned || r.new_events > 0 || !s.alive)) run.log.samples.push_back(sim::SampleOf(world, s));
  }
  if (record) {
    run.log.events = s.events;
    run.log.extra = controller.LogRecords();
    sim::CaptureCoverage(s, run.log);
    run.log.summary = EpisodeSummary(world, s);
  }
  return run;
}

nlohmann::json EpisodeSummary(const sim::World& world, const sim::EpisodeState& s) {
  const double t = s.time_s(world);
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : s.events)
    events.push_back({{"kind", sim::EventName(e.kind)}, {"time_s", e.time_s}, {"x", e.where.x}, {"y", e.where.y}});
  return {{"scenario", world.scenario().name},
          {"seed", s.seed},
          {"covered_m2", s.coverage.CoveredM2()},
          {"free_area_m2", world.FreeAreaM2()},
          {"rate_m2_per_min", t > 0.0 ? s.coverage.CoveredM2() / (t / 60.0) : 0.0},
          {"distance_m", s.distance_m},
          {"sim_seconds", t},
          {"ticks", s.tick},
          {"alive", s.alive},
          {"min_obstacle_clearance_m", s.min_obstacle_clearance_m},
          {"min_lethal_clearance_m", s.min_lethal_clearance_m},
          {"events", events}};
}

}  // namespace mldm::planner
