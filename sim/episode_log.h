/// @file
/// The episode log (`mldm-ast/episode-log@1`, JSON Lines, docs/FORMATS.md): what an episode did,
/// enough for `render` to draw it without re-running it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/coverage.h"
#include "sim/episode.h"
#include "sim/world.h"

namespace mldm::sim {

inline constexpr const char* kEpisodeLogFormat = "mldm-ast/episode-log@1";

struct TrajectorySample {
  double time_s = 0.0;
  Pose2 truth;
  Pose2 estimate;
  double v_mps = 0.0;
  double covered_m2 = 0.0;
};

struct EpisodeLog {
  nlohmann::json scenario_source;  ///< rebuilds the scenario (sim/scenario.h)
  std::uint64_t seed = 0;
  std::string controller;
  std::vector<TrajectorySample> samples;
  std::vector<Event> events;
  GridSpec coverage_grid;
  std::vector<std::uint8_t> covered;  ///< one byte per coverage cell, row-major
  nlohmann::json summary = nlohmann::json::object();
  /// Records of types this reader does not know (kept so that later layers can add their own).
  std::vector<nlohmann::json> extra;
};

TrajectorySample SampleOf(const World& world, const EpisodeState& s);
/// Copies the coverage mask of `s` into the log.
/// The coverage up to `until_s`, replayed from the sampled true poses (one noiseless scan each,
/// as the simulator covers; samples are taken at every scan): with the parameters the episode
/// ran with, it equals the episode's own coverage then.
CoverageMap ReplayCoverage(const World& world, const EpisodeLog& log, double until_s);
void CaptureCoverage(const EpisodeState& s, EpisodeLog& log);
/// The same replay, all of it: the time each coverage cell was first covered (cell order), NaN
/// for a cell never covered.
std::vector<double> FirstCoveredTimes(const World& world, const EpisodeLog& log);
/// Run lengths of alternating 0 and non-0 cells, in order, starting with 0 (a run of 0 cells
/// first when the first cell is non-0): the coverage record's coding, and the viewer's.
nlohmann::json RunLengths(const std::vector<std::uint8_t>& cells);

void WriteEpisodeLog(const std::string& path, const EpisodeLog& log);  ///< atomic
EpisodeLog ReadEpisodeLog(const std::string& path);                    ///< InputError when bad

}  // namespace mldm::sim
