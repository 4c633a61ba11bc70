/// @file
/// Boundaries of the free space of a raster as simplified polygons: marching squares over the
/// cell centres, Douglas-Peucker with a one-sided tolerance, and the check that the simplified
/// loops stay simple and apart. The cave generator (generate_cave.cpp) carves its chambers and
/// passages on such a raster and keeps these loops as its walls.
#pragma once

#include <cstddef>
#include <vector>

#include "sim/geometry.h"

namespace mldm::sim {

/// Values at cell centres, free where the value is > 0: cell (i, j) of nx x ny is centred at
/// origin + ((i + 0.5) cell_m, (j + 0.5) cell_m), its value at index j * nx + i.
struct ContourRaster {
  int nx = 0, ny = 0;
  double cell_m = 1.0;
  Vec2 origin;
  std::vector<double> value;
  std::size_t Index(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  Vec2 Center(int i, int j) const { return origin + Vec2{(i + 0.5) * cell_m, (j + 0.5) * cell_m}; }
};


std::vector<std::vector<Vec2>> TraceContours(const ContourRaster& raster);

// How far a simplified loop may stray from the raw one: into solid space (to the right of the
// loop, whose free side is on its left) and into free space. Straying into free space is held

struct LoopTolerance {
  double into_solid_m;
  double into_free_m;
};

/// Douglas-Peucker on a closed loop, anchored at point 0 and the point farthest from it, with
/// the one-sided tolerance above. Loops that would collapse below four points keep their
/// raster shape.
std::vector<Vec2> SimplifyLoop(const std::vector<Vec2>& loop, LoopTolerance tolerance);

/// Whether the segments ab and cd cross or touch.
bool SegmentsTouch(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

/// Which loops cross or touch another loop, or themselves away from neighbouring edges.
/// Every loop lies within [lo, hi].
std::vector<char> CrossingLoops(const std::vector<std::vector<Vec2>>& loops, Vec2 lo, Vec2 hi);

/// The free region's boundary as closed loops (free side on the left): simplified (0.15 m into
/// solid, 0.03 m into free space) where that keeps every loop simple and apart from the others,
/// else less (0.05 and 0.015 m), down to the raw raster contour. Every loop lies within [lo, hi].
std::vector<std::vector<Vec2>> TraceWallLoops(const ContourRaster& raster, Vec2 lo, Vec2 hi);

}  // namespace mldm::sim
