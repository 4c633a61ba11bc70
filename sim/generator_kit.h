/// @file
/// What the world generators share (sim/scenario.h's GenerateSubway, GenerateMaze and
/// GenerateCave, in generate_subway.cpp, generate_maze.cpp and generate_cave.cpp): random sizes
/// and shuffles, polygons, disjoint sets for spanning trees, the family parameters with their
/// defaults, and the wall grid of the subway and the maze. Internal: namespace generators.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/geometry.h"
#include "sim/input.h"
#include "sim/rng.h"
#include "sim/scenario.h"

namespace mldm::sim::generators {

/// n sizes drawn uniformly from [lo, hi): the column widths and row heights of a grid world.
inline std::vector<double> UniformSizes(Rng& rng, int n, double lo, double hi) {
  std::vector<double> sizes(static_cast<std::size_t>(n));
  for (double& v : sizes) v = rng.Uniform(lo, hi);
  return sizes;
}

constexpr double kPi = std::numbers::pi;
constexpr double kTerrainResolution_m = 0.5;
/// A drop-off is a large height discontinuity, which the terrain model reads as a 2 m step.
constexpr double kDropOffStep_m = 2.0;

inline Polygon Box(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

/// Every polygon we emit is counter-clockwise (positive signed area).
inline Polygon CounterClockwise(std::vector<Vec2> points) {
  if (PolygonArea(points) < 0.0) std::reverse(points.begin(), points.end());
  return Polygon{std::move(points)};
}

template <class T>
void Shuffle(std::vector<T>& items, Rng& rng) {
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[rng.Below(i)]);
}

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t count) : parent_(count) {
    for (std::size_t i = 0; i < count; ++i) parent_[i] = i;
  }
  std::size_t Find(std::size_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  /// False when a and b were already joined.
  bool Unite(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<std::size_t> parent_;
};

/// The family parameters under `generator.params`, each with its default when absent.
class Params {
 public:
  Params(const GeneratorSpec& gen, const std::string& file) : node_(gen.params, file, "generator.params") {}

  const JsonNode& node() const { return node_; }

  double Real(std::string_view key, double fallback, double lo, double hi) const {
    return node_.Has(key) ? node_.At(key).InRange(lo, hi) : fallback;
  }
  int Count(std::string_view key, int fallback, int lo, int hi) const {
    return node_.Has(key) ? static_cast<int>(node_.At(key).Integer(lo, hi)) : fallback;
  }
  /// A cross-parameter constraint lo <= hi. The defaults always satisfy it, so one of the two
  /// keys was given: blame the second if present, else the first.
  void RequireOrdered(std::string_view lo_key, double lo, std::string_view hi_key, double hi,
                      const std::string& problem) const {
    if (lo <= hi) return;
    if (node_.Has(hi_key)) node_.At(hi_key).Fail(problem);
    if (node_.Has(lo_key)) node_.At(lo_key).Fail(problem);
    node_.Fail(problem);
  }

 private:
  JsonNode node_;
};

/// A grid of rectangular cells separated by walls of one thickness, used by the subway (cells
/// are rooms) and the maze (cells are corridor pieces). Wall line i runs along x = line_x[i]
/// .. line_x[i] + wall_m; cell column c lies between wall lines c and c + 1.
struct WallGrid {
  double wall_m = 0.0;
  std::vector<double> col_width_m;
  std::vector<double> row_height_m;
  std::vector<double> line_x;
  std::vector<double> line_y;

  WallGrid(double wall, std::vector<double> widths, std::vector<double> heights)
      : wall_m(wall), col_width_m(std::move(widths)), row_height_m(std::move(heights)) {
    line_x.push_back(0.0);
    for (double w : col_width_m) line_x.push_back(line_x.back() + wall_m + w);
    line_y.push_back(0.0);
    for (double h : row_height_m) line_y.push_back(line_y.back() + wall_m + h);
  }
  int cols() const { return static_cast<int>(col_width_m.size()); }
  int rows() const { return static_cast<int>(row_height_m.size()); }
  double width_m() const { return line_x.back() + wall_m; }
  double height_m() const { return line_y.back() + wall_m; }
  double CellX0(int c) const { return line_x[c] + wall_m; }
  double CellX1(int c) const { return line_x[c + 1]; }
  double CellY0(int r) const { return line_y[r] + wall_m; }
  double CellY1(int r) const { return line_y[r + 1]; }
  Vec2 CellCenter(int r, int c) const { return {0.5 * (CellX0(c) + CellX1(c)), 0.5 * (CellY0(r) + CellY1(r))}; }
  double CellArea(int r, int c) const { return col_width_m[c] * row_height_m[r]; }
};

}  // namespace mldm::sim::generators
