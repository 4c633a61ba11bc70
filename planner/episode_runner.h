/// @file
/// The one episode loop: a world, a controller and the simulator state, stepped tick by tick,
/// and the recorder of what an episode log holds. `explore` (RunEpisode), `evaluate`, the robot
/// under stress (search/robot_system.h, and with it every search, estimate and replay) all step
/// episodes through RunTicks, so an episode is the same whoever runs it.
#pragma once

#include <cstdint>
#include <vector>

#include "planner/controller.h"
#include "sim/episode.h"
#include "sim/episode_log.h"

namespace mldm::planner {

/// An episode between ticks: the simulator's state, and whether its scan is new to the
/// controller (the first command of an episode sees a fresh scan).
struct EpisodeCursor {
  sim::EpisodeState state;
  bool scanned = true;
};

/// What watches an episode tick by tick: the recorder, the stillness monitor (planner/stillness.h).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  virtual void AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult& tick) = 0;
};

/// Several observers as one, in order.
class TickObservers final : public TickObserver {
 public:
  explicit TickObservers(std::vector<TickObserver*> observers) : observers_(std::move(observers)) {}
  void AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult& tick) override {
    for (TickObserver* o : observers_)
      if (o) o->AfterTick(world, state, tick);
  }

 private:
  std::vector<TickObserver*> observers_;
};

/// Records an episode for its log (docs/FORMATS.md): a sample of the trajectory after Reset and
/// at every scan, event and the end; then the events, the controller's records (decisions,
/// overlays), the coverage and the summary.
class EpisodeRecorder final : public TickObserver {
 public:
  /// Starts the log of an episode just reset with `seed`; the controller starts recording too.
  void Start(const sim::World& world, Controller& controller, std::uint64_t seed, const sim::EpisodeState& state);
  /// After each tick: a sample when the tick scanned, had an event or lost the robot.
  void AfterTick(const sim::World& world, const sim::EpisodeState& state, const sim::StepResult& tick) override;
  /// The log of the episode so far.
  sim::EpisodeLog Log(const sim::World& world, const sim::EpisodeState& state, const Controller& controller) const;

 private:
  sim::EpisodeLog log_;
};

/// Steps the episode with the controller until its tick reaches `end_tick`, the robot is lost,
/// or (stop_at_event) a tick has had an event; the observer, if any, sees every tick.
/// Returns the number of ticks stepped.
std::int64_t RunTicks(const sim::World& world, Controller& controller, EpisodeCursor& episode, std::int64_t end_tick,
                      bool stop_at_event = false, TickObserver* observer = nullptr);

struct EpisodeRun {
  sim::EpisodeState final_state;
  sim::EpisodeLog log;  ///< filled when recording
};

/// One whole episode: Reset(seed), then ticks until `sim_seconds` have passed or the robot is
/// lost (hazard); recorded when `record` is set, and seen by `observer` if given.
EpisodeRun RunEpisode(const sim::World& world, Controller& controller, std::uint64_t seed, double sim_seconds, bool record,
                      TickObserver* observer = nullptr);

/// The keys every episode summary has (docs/FORMATS.md): covered_m2, rate_m2_per_min,
/// distance_m, sim_seconds, events, ...; wall_seconds is added by the caller.
nlohmann::json EpisodeSummary(const sim::World& world, const sim::EpisodeState& final_state);

}  // namespace mldm::planner
