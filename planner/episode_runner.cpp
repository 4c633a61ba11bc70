#include "planner/episode_runner.h"

#include <cmath>

namespace mldm::planner {

void EpisodeRecorder::Start(const sim::World& world, Controller& controller, std::uint64_t seed,
                            const sim::EpisodeState& state) {
  log_ = {};
  log_.scenario_source = world.scenario().source;
  log_.seed = seed;
  log_.controller = controller.name();
  log_.samples.push_back(sim::SampleOf(world, state));
  controller.StartRecording();
}

void EpisodeRecorder::AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult& tick) {
  if (tick.scanned || tick.new_events > 0 || !state.alive) log_.samples.push_back(sim::SampleOf(world, state));
}

sim::EpisodeLog EpisodeRecorder::Log(const sim::World& world, const sim::EpisodeState& state,
                                     const Controller& controller) const {
  sim::EpisodeLog log = log_;
  log.events = state.events;
  log.extra = controller.LogRecords();
  sim::CaptureCoverage(state, log);
  log.summary = EpisodeSummary(world, state);
  return log;
}

std::int64_t RunTicks(const sim::World& world, Controller& controller, EpisodeCursor& episode, std::int64_t end_tick,
                      bool stop_at_event, TickObserver* observer) {
  sim::EpisodeState& s = episode.state;
  std::int64_t ticks = 0;
  while (s.tick < end_tick && s.alive) {
    const sim::VelocityCommand cmd = controller.Command(world, s, episode.scanned);
    const sim::StepResult r = sim::Step(world, s, cmd);
    episode.scanned = r.scanned;
    ++ticks;
    if (observer) observer->AfterTick(world, s, r);
    if (stop_at_event && r.new_events > 0) break;
  }
  return ticks;
}

EpisodeRun RunEpisode(const sim::World& world, Controller& controller, std::uint64_t seed, double sim_seconds, bool record,
                      TickObserver* observer) {
  EpisodeCursor episode{sim::Reset(world, seed)};
  EpisodeRecorder recorder;
  if (record) recorder.Start(world, controller, seed, episode.state);
  const auto ticks = static_cast<std::int64_t>(std::llround(sim_seconds * world.params().tick_hz));
  TickObservers observers({record ? &recorder : nullptr, observer});
  RunTicks(world, controller, episode, ticks, false, &observers);
  EpisodeRun run;
  if (record) run.log = recorder.Log(world, episode.state, controller);
  run.final_state = std::move(episode.state);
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
