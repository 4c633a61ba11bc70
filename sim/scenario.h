/// @file
/// The scenario: what the world looks like before anything moves. Read from the versioned JSON
/// format `mldm-ast/scenario@1` (docs/FORMATS.md) or produced by a procedural generator.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/geometry.h"

namespace mldm::sim {

inline constexpr const char* kScenarioFormat = "mldm-ast/scenario@1";

/// Risk features of the ground, the inputs of the traversability risk (sim/terrain.h).
struct TerrainFeatures {
  double slope_rad = 0.0;
  double step_m = 0.0;       ///< largest height discontinuity within a cell
  double roughness_m = 0.0;  ///< RMS height deviation within a cell
  bool operator==(const TerrainFeatures&) const = default;
};

/// A region painted onto the terrain field; later regions overwrite earlier ones.
struct TerrainRegion {
  Shape shape;
  TerrainFeatures features;
  bool lethal = false;  ///< a drop-off: entering it ends the robot
};

struct OccupancyGrid;  ///< sim/occupancy.h

/// A terrain layer from a grey-scale mask in the map_server format (its own resolution and
/// origin; a ROS costmap filter mask): each terrain cell takes the mask's occupancy value v at
/// its centre (sim/occupancy.h's rules). `feature` lethal: lethal where v >= lethal_min. Else
/// slope_rad, step_m or roughness_m: from + (to - from) v / 100 where v is 1 to 100. Free (0) and
/// unknown (-1) cells, and cells outside the mask, are left as they are.
struct TerrainMask {
  std::shared_ptr<const OccupancyGrid> grid;
  std::string feature;
  double from = 0.0, to = 0.0;
  int lethal_min = 100;
  nlohmann::json source;  ///< as a scenario names it: {"yaml": absolute path, "fingerprint", "feature", ...}
};

struct GeneratorSpec {
  std::string family;  ///< subway | maze | cave
  std::uint64_t seed = 1;
  nlohmann::json params = nlohmann::json::object();  ///< family parameters, defaults when absent
};

struct ScenarioSpec {
  std::string name;
  Vec2 bounds_min;  ///< the world is the box [bounds_min, bounds_max], closed by walls
  Vec2 bounds_max;
  Pose2 start;
  std::vector<Shape> walls;      ///< block motion and sight
  std::vector<Shape> obstacles;  ///< block motion and sight
  std::vector<Shape> fences;     ///< block motion, not sight: the LiDAR sees through them
  double terrain_resolution_m = 0.5;
  TerrainFeatures terrain_default;
  std::vector<TerrainMask> terrain_masks;  ///< painted before the regions, in order
  std::vector<TerrainRegion> terrain;
  std::optional<GeneratorSpec> generator;  ///< how it was made, when generated
  /// Free area the generator built (m2), computed from its own construction; 0 if hand-written.
  double stated_free_area_m2 = 0.0;
  /// The JSON this scenario was read from (generator form when generated): what a log or a
  /// case stores so that the scenario can be rebuilt exactly.
  nlohmann::json source;
};

/// The limits of a scenario (docs/RELIABILITY.md, "Limits"), besides its 5 km extent and the
/// grid cells of its terrain (sim/input.h): walls, obstacles, fences and terrain regions together.
inline constexpr std::size_t kMaxScenarioShapes = 100'000;
inline constexpr std::size_t kMaxScenarioVertices = 1'000'000;

/// Parses and validates a scenario document. `file` names the origin in error messages; relative
/// map paths (occupancy, terrain masks) are taken from `base_dir` (the current directory when
/// empty). The spec's source names every map by its absolute path and fingerprint, so that a case
/// replays from any directory and refuses a map that changed.
ScenarioSpec ParseScenario(const nlohmann::json& doc, const std::string& file, const std::string& base_dir = "");
/// Serializes the expanded geometry (no generator), e.g. to save a generated world.
nlohmann::json ScenarioToJson(const ScenarioSpec& spec);
/// `subway`, `maze`, `cave` (default generator parameters), `maze:SEED`, a path to a scenario
/// JSON, or a path to a map_server YAML (.yaml or .yml: the map's world, docs/SIMULATOR.md).
ScenarioSpec LoadScenario(const std::string& name_or_path);
/// Rebuilds a scenario from its stored source JSON (as kept in logs and cases).
ScenarioSpec ScenarioFromSource(const nlohmann::json& source, const std::string& origin);

/// The generators (sim/generators.cpp). Each reads its parameters from `gen.params` (unknown or
/// out-of-range ones are an InputError naming `file`) and fills bounds, start, geometry,
/// terrain and stated_free_area_m2.
ScenarioSpec GenerateSubway(const GeneratorSpec& gen, const std::string& file);
ScenarioSpec GenerateMaze(const GeneratorSpec& gen, const std::string& file);
ScenarioSpec GenerateCave(const GeneratorSpec& gen, const std::string& file);

}  // namespace mldm::sim
