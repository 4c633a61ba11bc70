// Frontiers: where known free space meets unknown space in the robot's map. Frontier cells are
// free cells with an unknown 4-neighbour; 8-connected frontier cells form clusters, and each
// cluster becomes a frontier with a goal (the cluster cell nearest its centroid) and a size.
#pragma once

#include <vector>

#include "planner/robot_map.h"

namespace mldm::planner {

struct Frontier {
  sim::Vec2 goal;      // a frontier cell of the cluster, nearest its centroid
  sim::Vec2 centroid;
  int cells = 0;       // frontier cells in the cluster
  double unknown_m2 = 0.0;  // unknown area within the gain radius of the goal: the expected gain
};

struct FrontierParams {
  int min_cells = 4;            // smaller clusters are noise
  double max_extent_m = 6.0;    // larger clusters are split so that each frontier is local
  double gain_radius_m = 4.0;   // the coverage radius: what the robot would see from there
};

// Every frontier of the map; with `lo`/`hi`, only frontier cells inside that box.
std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params);
std::vector<Frontier> ExtractFrontiers(const RobotMap& map, const FrontierParams& params, sim::Vec2 lo, sim::Vec2 hi);

}  // namespace mldm::planner
