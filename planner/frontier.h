/// @file
/// Frontiers: where the area the robot has covered meets area it has not. The task is coverage
/// (the paper's metric), and the LiDAR maps far beyond the coverage radius, so a frontier is the
/// edge of the covered region, not only of the known map: a frontier cell is a covered free cell
/// with a 4-neighbour that is neither covered nor occupied (free but not yet covered, or unknown).
/// 8-connected frontier cells form clusters; each becomes a frontier with a goal (the cluster cell
/// nearest its centroid) and an expected gain.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "planner/robot_map.h"

namespace mldm::planner {

struct Frontier {
  sim::Vec2 goal;      ///< a frontier cell of the cluster, nearest its centroid
  sim::Vec2 centroid;
  int cells = 0;       ///< frontier cells in the cluster
  double unknown_m2 = 0.0;  ///< uncovered, unoccupied area within the gain radius of the goal and in its view: the expected gain
};

struct FrontierParams {
  int min_cells = 2;            ///< smaller clusters are noise (a narrow opening, 1.5 m, gives 3)
  double max_extent_m = 6.0;    ///< larger clusters are split so that each frontier is local
  double gain_radius_m = 4.0;   ///< the coverage radius: what the robot would see from there
  /// "coverage": the edge of the covered area, gain = uncovered area (the coverage planners);
  /// "map": the edge of the known map, gain = unknown area (classic exploration, as HFE and NBV
  /// are in the works they come from).
  std::string source = "coverage";
};

/// Uncovered, unoccupied area within radius_m of p and in view of it (no occupied cell on the
/// line between the centres): what the robot could cover from p. The unknown inside and behind
/// walls does not count.
/// With unknown_only, only the area not yet mapped counts.
double ViewGain(const RobotMap& map, sim::Vec2 p, double radius_m, bool unknown_only = false);

/// Every frontier of the map; with `lo`/`hi`, only frontier cells inside that box.
std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params);
std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params, sim::Vec2 lo, sim::Vec2 hi);

/// ExtractFrontiers(map, params) with memory between calls on a map that evolves: frontier cells
/// are found again only in the map regions changed since the previous call (RobotMap's change
/// stamps), and a frontier's gain is reused when its goal is the same and no region within its
/// radius has changed. The frontiers are exactly ExtractFrontiers's. Copies share their memory
/// until one of them extracts again, so a planner holding one stays cheap to copy.
class FrontierCache {
 public:
  std::vector<Frontier> Extract(const RobotMap& map, const FrontierParams& params);
  /// The bytes a copy holds of its own (sim::TiledGrid::OwnBytes): a memory held by `holders`
  /// caches only is counted whole but for the tiles it shares.
  std::size_t OwnBytes(long holders) const;

 private:
  static constexpr std::uint64_t kNoStamp = std::numeric_limits<std::uint64_t>::max();
  struct Memory {
    sim::GridSpec grid;  ///< of the map the marks are of
    int occupied_logodds = 0, free_logodds = 0;
    std::vector<std::uint64_t> stamps;  ///< each region's stamp when last examined
    sim::TiledGrid<std::uint8_t, 4> marks;  ///< 1: a frontier cell (tiled: a copy shares the unchanged tiles)
    double gain_radius_m = 0.0;
    std::vector<std::pair<std::size_t, double>> gains;  ///< the last extraction's gains by goal cell
  };
  std::shared_ptr<Memory> coverage_, map_;  ///< one per frontier source
};

}  // namespace mldm::planner
