/// @file
/// A uniform grid over segments and circles for fast first-hit ray casts: the LiDAR's
/// geometry (walls and obstacles, not fences) and the motion geometry (with fences).
/// Box2D's tree answers the same query (World::CastRayBox2d) and is the test reference.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/geometry.h"
#include "sim/grid.h"

namespace mldm::sim {

class RayGrid {
 public:
  RayGrid() = default;
  RayGrid(std::vector<Segment> segments, std::vector<Circle> circles, Vec2 lo, Vec2 hi, double cell_m);

  /// Distance along the unit direction d from o to the first hit, or max_range if none.
  double Cast(Vec2 o, Vec2 d, double max_range) const;
  /// True when the straight segment a->b crosses any primitive.
  bool Blocked(Vec2 a, Vec2 b) const;

  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Circle>& circles() const { return circles_; }

 private:
  static constexpr std::uint32_t kCircleBit = 0x80000000u;
  double HitInCell(std::size_t cell, Vec2 o, Vec2 d, double best) const;

  GridSpec grid_;
  std::vector<std::uint32_t> cell_start_;  ///< CSR offsets, size() + 1
  std::vector<std::uint32_t> items_;       ///< segment index, or circle index | kCircleBit
  std::vector<Segment> segments_;
  std::vector<Vec2> edges_;  ///< each segment's b - a, as RaySegment forms it
  std::vector<Circle> circles_;
};

}  // namespace mldm::sim
