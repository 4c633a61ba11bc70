#include "sim/chart.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "sim/input.h"

namespace mldm::sim {

namespace {

struct Rgb {
  double r, g, b;
};
// A palette that stays distinguishable in print and for common colour-vision deficiencies
// (Okabe and Ito's).
constexpr Rgb kPalette[] = {{0.0, 0.45, 0.70}, {0.84, 0.37, 0.0}, {0.0, 0.62, 0.45}, {0.80, 0.47, 0.65},
                            {0.90, 0.62, 0.0}, {0.34, 0.71, 0.91}, {0.60, 0.60, 0.60}, {0.94, 0.89, 0.26}};

// Round tick steps (1, 2, 5 times a power of ten) giving about `count` ticks over [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int count) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::string Format(double v) {
  char buf[32];
  const double a = std::fabs(v);
  if (a != 0.0 && (a >= 1e6 || a < 1e-3)) std::snprintf(buf, sizeof buf, "%.0e", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void Text(cairo_t* cr, double x, double y, const std::string& s, double size, double align_x, double align_y,
          bool bold = false, bool vertical = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  if (vertical) cairo_rotate(cr, -std::numbers::pi / 2);
  cairo_move_to(cr, -align_x * e.width - e.x_bearing, -align_y * e.height - e.y_bearing);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

void Write(const std::string& out_path, int width, int height, const std::function<void(cairo_t*)>& draw) {
  const auto dot = out_path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : out_path.substr(dot);
  if (ext != ".png" && ext != ".svg")
    throw InputError(out_path, "--out", out_path, "the chart must end in .png or .svg");
  WriteFileAtomicVia(out_path, [&](const std::string& tmp) {
    cairo_surface_t* surface = ext == ".png" ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height)
                                             : cairo_svg_surface_create(tmp.c_str(), width, height);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    draw(cr);
    cairo_destroy(cr);
    cairo_status_t status = CAIRO_STATUS_SUCCESS;
    if (ext == ".png") status = cairo_surface_write_to_png(surface, tmp.c_str());
    cairo_surface_finish(surface);
    if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (status != CAIRO_STATUS_SUCCESS)
      throw InputError(out_path, "", "", std::string("cannot write the chart: ") + cairo_status_to_string(status));
  });
}

struct Frame {
  double left = 80, right = 20, top = 50, bottom = 60;
  double x0, x1, y0, y1;  // data range
  bool log_x = false, log_y = false;
  double w, h;            // plot area
  double X(double x) const {
    const double t = log_x ? (std::log10(x) - std::log10(x0)) / (std::log10(x1) - std::log10(x0)) : (x - x0) / (x1 - x0);
    return left + t * w;
  }
  double Y(double y) const {
    const double t = log_y ? (std::log10(y) - std::log10(y0)) / (std::log10(y1) - std::log10(y0)) : (y - y0) / (y1 - y0);
    return top + h - t * h;
  }
};

std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> t;
  for (double p = std::floor(std::log10(lo)); p <= std::ceil(std::log10(hi)); ++p)
    if (const double v = std::pow(10.0, p); v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
  return t;
}

void Axes(cairo_t* cr, const Frame& f, const std::string& title, const std::string& x_label, const std::string& y_label,
          bool x_axis_numeric) {
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  Text(cr, f.left + f.w / 2, 18, title, 16, 0.5, 0.0, true);
  cairo_set_line_width(cr, 1.0);
  const auto yt = f.log_y ? LogTicks(f.y0, f.y1) : NiceTicks(f.y0, f.y1, 6);
  for (double t : yt) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, f.left, f.Y(t));
    cairo_line_to(cr, f.left + f.w, f.Y(t));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    Text(cr, f.left - 6, f.Y(t), Format(t), 11, 1.0, 0.5);
  }
  if (x_axis_numeric) {
    const auto xt = f.log_x ? LogTicks(f.x0, f.x1) : NiceTicks(f.x0, f.x1, 8);
    for (double t : xt) {
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      cairo_move_to(cr, f.X(t), f.top + f.h);
      cairo_line_to(cr, f.X(t), f.top + f.h + 4);
      cairo_stroke(cr);
      Text(cr, f.X(t), f.top + f.h + 8, Format(t), 11, 0.5, 0.0);
    }
  }
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  cairo_rectangle(cr, f.left, f.top, f.w, f.h);
  cairo_stroke(cr);
  Text(cr, f.left + f.w / 2, f.top + f.h + 34, x_label, 13, 0.5, 0.0);
  Text(cr, 18, f.top + f.h / 2, y_label, 13, 0.5, 0.5, false, true);
}

}  // namespace

void WriteChart(const LineChart& c, const std::string& out_path) {
  Frame f;
  f.log_x = c.log_x;
  f.w = c.width_px - f.left - f.right - 150;  // room for the legend on the right
  f.h = c.height_px - f.top - f.bottom;
  f.x0 = f.y0 = INFINITY;
  f.x1 = f.y1 = -INFINITY;
  for (const auto& s : c.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (c.log_x && s.x[i] <= 0)) continue;
      f.x0 = std::min(f.x0, s.x[i]);
      f.x1 = std::max(f.x1, s.x[i]);
      const double lo = i < s.lo.size() ? std::min(s.lo[i], s.y[i]) : s.y[i];
      const double hi = i < s.hi.size() ? std::max(s.hi[i], s.y[i]) : s.y[i];
      f.y0 = std::min(f.y0, lo);
      f.y1 = std::max(f.y1, hi);
    }
  if (!std::isfinite(f.x0)) f.x0 = 0, f.x1 = 1, f.y0 = 0, f.y1 = 1;
  if (f.x1 <= f.x0) f.x1 = f.x0 + 1;
  if (f.y0 > 0 && f.y0 < 0.3 * f.y1) f.y0 = 0;  // start at zero when that loses little
  const double pad = 0.05 * std::max(f.y1 - f.y0, 1e-12);
  f.y1 += pad;
  if (f.y0 != 0) f.y0 -= pad;
  Write(out_path, c.width_px, c.height_px, [&](cairo_t* cr) {
    Axes(cr, f, c.title, c.x_label, c.y_label, true);
    cairo_save(cr);
    cairo_rectangle(cr, f.left, f.top, f.w, f.h);
    cairo_clip(cr);
    for (std::size_t k = 0; k < c.series.size(); ++k) {
      const auto& s = c.series[k];
      const Rgb col = kPalette[k % std::size(kPalette)];
      const std::size_t n = std::min(s.x.size(), s.y.size());
      if (s.lo.size() == n && s.hi.size() == n && n > 1) {
        cairo_set_source_rgba(cr, col.r, col.g, col.b, 0.18);
        for (std::size_t i = 0; i < n; ++i) (i ? cairo_line_to : cairo_move_to)(cr, f.X(s.x[i]), f.Y(s.hi[i]));
        for (std::size_t i = n; i-- > 0;) cairo_line_to(cr, f.X(s.x[i]), f.Y(s.lo[i]));
        cairo_close_path(cr);
        cairo_fill(cr);
      }
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
      cairo_set_line_width(cr, 2.0);
      bool started = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i]) || (c.log_x && s.x[i] <= 0)) {
          started = false;
          continue;
        }
        (started ? cairo_line_to : cairo_move_to)(cr, f.X(s.x[i]), f.Y(s.y[i]));
        started = true;
      }
      cairo_stroke(cr);
    }
    cairo_restore(cr);
    for (std::size_t k = 0; k < c.series.size(); ++k) {
      const Rgb col = kPalette[k % std::size(kPalette)];
      const double lx = f.left + f.w + 16, ly = f.top + 10 + 22.0 * static_cast<double>(k);
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
      cairo_set_line_width(cr, 3.0);
      cairo_move_to(cr, lx, ly);
      cairo_line_to(cr, lx + 24, ly);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      Text(cr, lx + 30, ly, c.series[k].name, 12, 0.0, 0.5);
    }
  });
}

void WriteChart(const BarChart& c, const std::string& out_path) {
  Frame f;
  f.log_y = c.log_y;
  f.w = c.width_px - f.left - f.right;
  f.h = c.height_px - f.top - f.bottom;
  f.x0 = 0;
  f.x1 = std::max<double>(1.0, static_cast<double>(c.bars.size()));
  f.y0 = c.log_y ? INFINITY : 0.0;
  f.y1 = -INFINITY;
  for (const auto& b : c.bars) {
    f.y1 = std::max({f.y1, b.value, b.hi});
    if (c.log_y)
      for (double v : {b.value, b.lo})
        if (v > 0) f.y0 = std::min(f.y0, v);
  }
  if (!std::isfinite(f.y1) || f.y1 <= 0) f.y1 = 1;
  if (c.log_y) {
    if (!std::isfinite(f.y0)) f.y0 = f.y1 / 10;
    f.y0 = std::pow(10.0, std::floor(std::log10(f.y0)));
    f.y1 = std::pow(10.0, std::ceil(std::log10(f.y1 * 1.0001)));
  } else {
    f.y1 *= 1.08;
  }
  Write(out_path, c.width_px, c.height_px, [&](cairo_t* cr) {
    Axes(cr, f, c.title, "", c.y_label, false);
    for (std::size_t k = 0; k < c.bars.size(); ++k) {
      const Bar& b = c.bars[k];
      const Rgb col = kPalette[k % std::size(kPalette)];
      const double cx = f.X(static_cast<double>(k) + 0.5), half = 0.3 * f.w / f.x1;
      const double base = f.Y(f.y0), top = f.Y(std::max(b.value, f.y0));
      cairo_set_source_rgb(cr, col.r, col.g, col.b);
      cairo_rectangle(cr, cx - half, top, 2 * half, base - top);
      cairo_fill(cr);
      if (b.lo != b.value || b.hi != b.value) {
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_set_line_width(cr, 1.5);
        const double ylo = f.Y(std::max(b.lo, f.y0)), yhi = f.Y(std::max(b.hi, f.y0));
        cairo_move_to(cr, cx, ylo);
        cairo_line_to(cr, cx, yhi);
        cairo_move_to(cr, cx - half / 3, ylo);
        cairo_line_to(cr, cx + half / 3, ylo);
        cairo_move_to(cr, cx - half / 3, yhi);
        cairo_line_to(cr, cx + half / 3, yhi);
        cairo_stroke(cr);
      }
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      Text(cr, cx, f.top + f.h + 8, b.label, 11, 0.5, 0.0);
    }
  });
}

}  // namespace mldm::sim
