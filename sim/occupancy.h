/// @file
/// Occupancy-grid maps in the ROS map_server format (a YAML file beside a PGM or PNG image), ROS 1
/// and ROS 2 (nav2) alike, turned into the cells a world is built from (docs/SIMULATOR.md,
/// "Occupancy-grid maps"). The rules follow map_server's documentation
/// (wiki.ros.org/map_server, "Value Interpretation"; docs.nav2.org, "Map Server"):
///
///   x = the mean of the pixel's colour channels (0..255), and in trinary mode its opacity too;
///   p = (255 - x) / 255, or x / 255 with negate;
///   trinary: p > occupied_thresh is occupied (100), p < free_thresh free (0), else unknown (-1);
///   scale:   a pixel that is not opaque is unknown; else occupied and free as above, and in
///            between 1 + 98 (p - free_thresh) / (occupied_thresh - free_thresh), truncated (1..99,
///            as ROS 1's map_server computes it);
///   raw:     x itself (negate ignored, as nav2 does), 0..100, anything above unknown.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/geometry.h"

namespace mldm::sim {

/// What a map reader accepts at most (each is an InputError past it, naming the file).
struct MapLimits {
  std::int64_t max_cells = 25'000'000;       ///< width x height (5000 x 5000)
  std::int64_t max_file_bytes = 200'000'000; ///< the image file
  std::int64_t max_yaml_bytes = 1'000'000;   ///< the YAML file
  std::int64_t max_regions = 20'000;         // separate free regions and solid islands (a world's wall loops)
};

/// An 8-bit image as read: `channels` values a pixel (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA),
/// rows from the top, as stored.
struct RawImage {
  int width = 0, height = 0, channels = 1;
  std::vector<std::uint8_t> data;  ///< row-major, channels interleaved
};

/// Reads a PGM (P5 binary or P2 text, any maxval up to 65535, scaled to 0..255 by rounding) or a
/// PNG (any bit depth and colour type: palettes expanded, 16 bits scaled to 8). The kind comes
/// from the file's first bytes, not its name. InputError naming `path` on any problem.
RawImage ReadImage(const std::string& path, const MapLimits& limits = {});

enum class MapMode { kTrinary, kScale, kRaw };

struct MapMeta {
  std::string image;        ///< as written in the YAML
  std::string image_path;   ///< resolved: absolute, or relative to the YAML's directory
  double resolution_m = 0.0;
  Pose2 origin;             ///< the lower-left pixel's corner, yaw counterclockwise
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

/// Parses a map_server YAML (yaml-cpp): image, resolution and origin are required; negate,
/// occupied_thresh and free_thresh default as map_saver writes them (0, 0.65, 0.196) and mode to
/// trinary. Unknown fields, thresholds outside [0, 1], free_thresh >= occupied_thresh and a
/// resolution that is not positive are InputErrors naming the file and the field.
MapMeta ReadMapYaml(const std::string& yaml_path, const MapLimits& limits = {});

/// The occupancy value of one pixel by the rules above: -1 unknown, 0 free, 1..99, 100 occupied.
/// `px` holds `channels` values.
int ClassifyPixel(const std::uint8_t* px, int channels, const MapMeta& meta);

/// A classified map: value (i, j) counts i from the left and j from the BOTTOM (ROS's cell
/// order: image row height - 1 - j), index j * width + i.
struct OccupancyGrid {
  int width = 0, height = 0;
  double resolution_m = 0.0;
  Pose2 origin;
  std::vector<std::int8_t> value;
  std::uint64_t fingerprint = 0;  ///< of the YAML's and the image's bytes

  std::int8_t At(int i, int j) const { return value[static_cast<std::size_t>(j) * width + i]; }
  /// The world point of cell (i, j)'s centre, and the cell a world point lies in (false outside).
  Vec2 CellCenter(int i, int j) const;
  bool CellAt(Vec2 p, int& i, int& j) const;
  /// The world box that holds the whole grid (its rotated corners' bounds).
  void Bounds(Vec2& lo, Vec2& hi) const;
};

/// Reads the YAML and its image and classifies every pixel. InputError naming the YAML (or the
/// image) and the field on any problem, including a grid above limits.max_cells.
OccupancyGrid LoadOccupancyGrid(const std::string& yaml_path, const MapLimits& limits = {});

/// A 64-bit fingerprint of bytes (a map's files: a case that names a map needs the same map).
std::uint64_t BytesFingerprint(const std::string& bytes);

}  // namespace mldm::sim
