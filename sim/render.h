/// @file
/// Pictures of a world and of what an episode did in it, drawn with cairo to PNG or SVG.
#pragma once

#include <string>

#include "sim/episode_log.h"
#include "sim/world.h"

namespace mldm::sim {

struct RenderOptions {
  int max_side_px = 1600;  ///< the longer side of the map area
  std::string title;       ///< drawn above the map; empty: the scenario name
  /// Draw only this part of the world (a zoom); empty (lo == hi): the whole world.
  Vec2 region_lo, region_hi;
  /// When set (>= 0), draw the episode up to this time only, with the planner's decision then.
  double at_s = -1.0;
};

/// Draws the scenario (free space, terrain risk heat map, lethal drop-offs, walls, obstacles,
/// fences, start) and, when `log` is given, the covered area, the path and the events.
/// The format follows the extension of `out_path` (.png or .svg); written atomically.
void Render(const World& world, const EpisodeLog* log, const std::string& out_path, const RenderOptions& options = {});

}  // namespace mldm::sim
