/// @file
/// The robot's own map, built only from what it senses, in its estimated frame: occupancy by
/// log-odds from LiDAR ray tracing, and the area it believes it has covered (the coverage
/// metric's definition applied to its own scan and pose estimate). Localization
/// error therefore shows up in the map, as it would on a real robot.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/grid.h"

namespace mldm::planner {

enum class CellState : std::uint8_t { kUnknown, kFree, kOccupied };

struct MapParams {
  double resolution_m = 0.5;
  double max_trace_m = 12.0;     ///< free space is traced along each beam up to this range
  int hit_logodds = 9;           ///< tenths of a nat added for a return in the cell
  int miss_logodds = -4;         ///< added for a beam passing through
  int clamp_logodds = 40;        ///< saturation, so the map can still change its mind
  int occupied_logodds = 6;      ///< above this a cell is occupied
  int free_logodds = -3;         ///< below this a cell is free
  double clear_core = 0.25;      ///< an occupied cell is cleared only by beams this near its centre (in cells)
  double latch_range_m = 2.0;    ///< a return this close latches its cell occupied: no beam clears it again
                                 ///< (fences return points only near; from afar beams pass through them)
  double coverage_radius_m = 4.0;  ///< what the robot believes it covers (the paper's metric)
};

class RobotMap {
 public:
  RobotMap() = default;
  /// A map over the box [lo, hi] (the world's bounds plus a margin).
  RobotMap(sim::Vec2 lo, sim::Vec2 hi, const MapParams& params);

  /// Integrates one scan taken at `pose` (the estimate): beam i at pose.theta + BeamAngle(i, n).
  void Integrate(const sim::Pose2& pose, const std::vector<float>& scan, double lidar_range_m);

  /// Sets a cell's state outright (hand-built maps in tests and examples).
  void Set(int ix, int iy, CellState state);
  void SetSeen(int ix, int iy);

  const sim::GridSpec& grid() const { return grid_; }
  const MapParams& params() const { return params_; }
  CellState State(int ix, int iy) const;
  /// State(x, iy) for x = x0..x1 (all inside the map) into out, a row at a time.
  void StateRow(int x0, int x1, int iy, CellState* out) const;
  CellState StateAt(sim::Vec2 p) const;
  int LogOdds(int ix, int iy) const { return logodds_.Get(ix, iy); }
  bool Seen(int ix, int iy) const { return seen_.Get(ix, iy) != 0; }
  /// Seen for the cells x0..x1 of row iy (all on the map), into out[0 .. x1 - x0] (1: seen).
  void SeenRow(int x0, int x1, int iy, std::uint8_t* out) const { seen_.CopyRow(x0, x1, iy, out); }
  /// False when no cell of the block (TiledGrid tile) holding (ix, iy) has ever been observed:
  /// lets whole-map scans skip the unexplored part of the map.
  bool BlockTouched(int ix, int iy) const { return logodds_.TileWritten(ix, iy); }
  static constexpr int kBlock = sim::TiledGrid<std::int8_t>::kTile;
  std::size_t seen_cells() const { return seen_count_; }
  /// Change tracking, for consumers that redo work only where the map changed (frontier
  /// extraction): the map is divided into regions of kRegion x kRegion cells, and each region
  /// carries the stamp of the last change to any of its cells (log-odds or believed coverage).
  /// Stamps come from one process-wide counter, drawn afresh by every call that changes the map,
  /// so they are unique across maps and copies: a region whose stamp is the same as when a
  /// consumer last looked has not changed since. 0: never changed.
  static constexpr int kRegion = 16;
  int regions_x() const { return regions_x_; }
  int regions_y() const { return regions_y_; }
  std::uint64_t RegionStamp(int rx, int ry) const { return region_stamp_[static_cast<std::size_t>(ry) * regions_x_ + rx]; }
  /// The bytes a copy holds of its own (sim::TiledGrid::OwnBytes): tiles held by `holders` maps.
  std::size_t OwnBytes(long holders) const {
    return logodds_.OwnBytes(holders) + seen_.OwnBytes(holders) + region_stamp_.capacity() * sizeof(std::uint64_t);
  }
  /// Cells known (free or occupied): a measure of explored area.
  std::size_t known_cells() const { return known_count_; }

 private:
  void Add(int ix, int iy, int delta);
  /// Marks the region of (ix, iy) changed by the current call (stamp_).
  void Touch(int ix, int iy) {
    region_stamp_[static_cast<std::size_t>(iy / kRegion) * regions_x_ + ix / kRegion] = stamp_;
  }
  static std::uint64_t NextStamp();
  static constexpr std::int8_t kLatched = 127;  ///< the log-odds of a latched cell

  sim::GridSpec grid_;
  MapParams params_;
  sim::TiledGrid<std::int8_t> logodds_;
  sim::TiledGrid<std::uint8_t> seen_;
  std::size_t seen_count_ = 0;
  std::size_t known_count_ = 0;
  int regions_x_ = 0, regions_y_ = 0;
  std::vector<std::uint64_t> region_stamp_;
  std::uint64_t stamp_ = 0;  ///< the stamp of the change being made
};

}  // namespace mldm::planner
