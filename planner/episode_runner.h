// Runs one episode: a world, a controller, a seed and a duration; records what a log needs.
#pragma once

#include <cstdint>

#include "planner/controller.h"
#include "sim/episode_log.h"

namespace mldm::planner {

struct EpisodeRun {
  sim::EpisodeState final_state;
  sim::EpisodeLog log;  // filled when recording
};

// Steps until `sim_seconds` have passed or the robot is lost (hazard). Samples the trajectory
// at every scan when `record` is set.
EpisodeRun RunEpisode(const sim::World& world, Controller& controller, std::uint64_t seed, double sim_seconds, bool record);

// The keys every episode summary has (docs/FORMATS.md): covered_m2, rate_m2_per_min,
// distance_m, sim_seconds, events, ...; wall_seconds is added by the caller.
nlohmann::json EpisodeSummary(const sim::World& world, const sim::EpisodeState& final_state);

}  // namespace mldm::planner
