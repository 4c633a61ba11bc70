/// @file
/// Charts for reports, drawn with cairo to PNG or SVG: lines with optional shaded bands (a
/// mean with its interval over time, say) and bars with error bars. Axes are linear, or
/// logarithmic in x.
#pragma once

#include <string>
#include <vector>

namespace mldm::sim {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  ///< optional band around y (same length as y), e.g. a 95% interval
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  bool log_x = false;
  int width_px = 900, height_px = 560;
};

struct Bar {
  std::string label;
  double value = 0.0, lo = 0.0, hi = 0.0;  ///< lo == hi == value: no error bar
};

struct BarChart {
  std::string title, y_label;
  std::vector<Bar> bars;
  bool log_y = false;
  int width_px = 900, height_px = 560;
};

/// The format follows the extension of `out_path` (.png or .svg); written atomically. Bad paths
/// raise InputError.
void WriteChart(const LineChart& chart, const std::string& out_path);
void WriteChart(const BarChart& chart, const std::string& out_path);

}  // namespace mldm::sim
