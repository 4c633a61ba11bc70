/// @file
/// The immutable world, built once from a scenario and shared read-only by every thread:
/// static geometry in a Box2D world (used only for queries), the LiDAR and motion ray grids,
/// the terrain field, and the free space to cover.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sim/params.h"
#include "sim/ray_grid.h"
#include "sim/scenario.h"
#include "sim/terrain.h"

class b2World;

namespace mldm::sim {

class World {
 public:
  /// Throws InputError when the scenario cannot be simulated (e.g. the start pose collides).
  World(ScenarioSpec scenario, SimParams params);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const ScenarioSpec& scenario() const { return scenario_; }
  const SimParams& params() const { return params_; }
  const TerrainField& terrain() const { return terrain_; }
  const GridSpec& coverage_grid() const { return coverage_grid_; }

  /// First LiDAR return from `origin` along `angle` (walls and obstacles; fences are seen
  /// through), or max_range when nothing is hit.
  double CastRay(Vec2 origin, double angle, double max_range) const;
  double CastRayDir(Vec2 origin, Vec2 unit_dir, double max_range) const { return sight_.Cast(origin, unit_dir, max_range); }
  /// A noiseless scan of `ranges.size()` beams evenly spaced from pose.theta - pi.
  void Scan(const Pose2& pose, double max_range, std::span<float> ranges) const;
  /// Angle of beam i of n relative to the robot heading.
  static double BeamAngle(int i, int n);
  /// {cos, sin} of BeamAngle(i, n) for every i: the same values, worked out once per n (and thread).
  static const std::vector<Vec2>& BeamUnitVectors(int n);
  /// The first fence along the ray within max_range (max_range if none): the LiDAR's close-range
  /// view of fences (LidarParams::fence_detect_range_m).
  double CastRayFences(Vec2 origin, Vec2 unit_dir, double max_range) const {
    return has_fences_ ? fences_.Cast(origin, unit_dir, max_range) : max_range;
  }
  bool has_fences() const { return has_fences_; }
  const std::vector<Vec2>& beam_directions() const { return beam_dirs_; }
  /// True when the straight line a->b crosses motion-blocking geometry (fences included).
  bool MotionBlocked(Vec2 a, Vec2 b) const { return motion_.Blocked(a, b); }

  /// Distance between the footprint and everything that blocks motion, capped at cap_m;
  /// 0 when they touch. Candidates from Box2D's broad-phase tree, exact distances ours.
  double FootprintClearance(const OrientedBox& box, double cap_m) const;
  /// Distance from a point to the nearest motion-blocking geometry, capped.
  double PointClearance(Vec2 p, double cap_m) const;
  OrientedBox Footprint(const Pose2& pose) const {
    return {pose, params_.robot.length_m / 2, params_.robot.width_m / 2};
  }

  /// Box2D's own answers to the same questions, single-threaded test references
  /// (b2Distance increments unsynchronized global counters, so it is not used on hot paths).
  double CastRayBox2d(Vec2 origin, double angle, double max_range, bool include_fences) const;
  double FootprintClearanceBox2d(const OrientedBox& box, double cap_m) const;

  /// Free space: coverage-grid cells whose centres are reachable from the start without
  /// crossing motion-blocking geometry (4-neighbour flood fill, centre to centre).
  const std::vector<std::uint8_t>& free_cells() const { return free_cells_; }
  /// The same flood fill through sight-blocking geometry only: free cells plus those seen
  /// through fences, which the robot can see (and cover) but not reach.
  const std::vector<std::uint8_t>& seen_cells() const { return seen_cells_; }
  double FreeAreaM2() const { return static_cast<double>(free_cell_count_) * coverage_grid_.CellArea(); }

 private:
  void BuildBox2d();
  void BuildFreeSpace();
  template <typename F>
  void ForEachCandidate(Vec2 lo, Vec2 hi, F&& f) const;

  ScenarioSpec scenario_;
  SimParams params_;
  TerrainField terrain_;
  GridSpec coverage_grid_;
  RayGrid sight_;   ///< walls, obstacles, bounds
  RayGrid motion_;  ///< the same plus fences
  RayGrid fences_;  ///< fences alone
  bool has_fences_ = false;
  /// Box2D fixture user data indexes this table: the primitives behind each fixture.
  struct FixturePrimitives {
    std::uint32_t first_segment = 0;
    std::uint32_t segment_count = 0;  ///< for a chain, its child edges in order
    std::int32_t circle = -1;
    bool is_chain = false;     ///< Box2D chain: one broad-phase proxy per edge
    bool solid = false;        ///< a polygon: a footprint wholly inside it is in contact
    bool blocks_sight = true;
  };
  std::vector<FixturePrimitives> fixtures_;
  std::vector<Vec2> beam_dirs_;  ///< unit vectors of the LiDAR beams relative to the heading
  std::unique_ptr<b2World> b2world_;
  std::vector<std::uint8_t> free_cells_;
  std::vector<std::uint8_t> seen_cells_;
  std::size_t free_cell_count_ = 0;
};

}  // namespace mldm::sim
