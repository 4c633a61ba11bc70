#include "sim/render.h"

#include "sim/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <cairo-svg.h>
#include <cairo.h>

#include "sim/input.h"

namespace mldm::sim {

namespace {

struct Rgb {
  double r, g, b;
};

constexpr Rgb kSolid{0.80, 0.80, 0.80};
constexpr Rgb kUnreachable{0.50, 0.60, 0.85};
constexpr Rgb kFree{1.0, 1.0, 1.0};
constexpr Rgb kLethal{0.30, 0.0, 0.36};
constexpr Rgb kCovered{0.25, 0.55, 0.95};
constexpr Rgb kWall{0.18, 0.18, 0.20};
constexpr Rgb kFence{0.95, 0.55, 0.0};
constexpr Rgb kPath{0.85, 0.05, 0.10};
constexpr Rgb kStart{0.05, 0.65, 0.20};
constexpr Rgb kLocalPolicy{0.0, 0.70, 0.85};
constexpr Rgb kGlobalPolicy{0.95, 0.50, 0.0};
constexpr Rgb kGraphEdge{0.10, 0.60, 0.10};
constexpr Rgb kBreadcrumb{0.50, 0.30, 0.10};
constexpr Rgb kFrontier{1.0, 0.85, 0.0};
constexpr Rgb kAstar{0.85, 0.0, 0.75};

Rgb Mix(Rgb a, Rgb b, double t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }

// Risk 0 -> white, small -> yellow, 1 -> red.
Rgb RiskColor(double risk) {
  if (risk <= 0.0) return kFree;
  const Rgb yellow{1.0, 0.92, 0.35}, red{0.90, 0.15, 0.10};
  return risk < 0.15 ? Mix(kFree, yellow, risk / 0.15) : Mix(yellow, red, (risk - 0.15) / 0.85);
}

std::uint32_t Pack(Rgb c) {
  auto byte = [](double v) { return static_cast<std::uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  return 0xFF000000u | (byte(c.r) << 16) | (byte(c.g) << 8) | byte(c.b);
}

void SetColor(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

void TracePoints(cairo_t* cr, const std::vector<Vec2>& pts, bool closed) {
  cairo_move_to(cr, pts[0].x, pts[0].y);
  for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr, pts[i].x, pts[i].y);
  if (closed) cairo_close_path(cr);
}

void TraceShape(cairo_t* cr, const Shape& s) {
  if (const auto* c = std::get_if<Circle>(&s)) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, c->center.x, c->center.y, c->radius, 0, 2 * std::numbers::pi);
  } else if (const auto* p = std::get_if<Polygon>(&s)) {
    TracePoints(cr, p->points, true);
  } else {
    const auto& ch = std::get<Chain>(s);
    TracePoints(cr, ch.points, ch.closed);
  }
}

// Draws solid shapes filled and chains as lines; line widths are given in pixels.
void DrawSolid(cairo_t* cr, const Shape& s, double px) {
  SetColor(cr, kWall);
  TraceShape(cr, s);
  if (std::holds_alternative<Chain>(s)) {
    cairo_set_line_width(cr, 2.0 * px);
    cairo_stroke(cr);
  } else {
    cairo_fill(cr);
  }
}

void Legend(cairo_t* cr, double x, double y, Rgb c, const char* label, bool line = false) {
  SetColor(cr, c);
  if (line) {
    cairo_set_line_width(cr, 3);
    cairo_move_to(cr, x, y + 6);
    cairo_line_to(cr, x + 18, y + 6);
    cairo_stroke(cr);
  } else {
    cairo_rectangle(cr, x, y, 18, 12);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_move_to(cr, x + 24, y + 11);
  cairo_show_text(cr, label);
}

}  // namespace

void Render(const World& world, const EpisodeLog* log, const std::string& out_path, const RenderOptions& options) {
  const auto dot = out_path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : out_path.substr(dot);
  if (ext != ".png" && ext != ".svg")
    throw InputError(out_path, "--out", out_path, "the picture must end in .png or .svg");

  const ScenarioSpec& sc = world.scenario();
  const bool zoom = options.region_hi.x > options.region_lo.x && options.region_hi.y > options.region_lo.y;
  const Vec2 view_lo = zoom ? options.region_lo : sc.bounds_min;
  const Vec2 size = (zoom ? options.region_hi : sc.bounds_max) - view_lo;
  const double scale = options.max_side_px / std::max(size.x, size.y);
  const double px = 1.0 / scale;  // one pixel in metres
  const int margin = 16, title_h = 40, legend_h = 34;
  const int map_w = static_cast<int>(std::ceil(size.x * scale)), map_h = static_cast<int>(std::ceil(size.y * scale));
  const int width = map_w + 2 * margin, height = map_h + 2 * margin + title_h + legend_h;

  // The raster layers at coverage-grid resolution: free space, true terrain risk, lethal
  // cells, covered area.
  const GridSpec& g = world.coverage_grid();
  cairo_surface_t* raster = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, g.nx, g.ny);
  {
    cairo_surface_flush(raster);
    auto* data = cairo_image_surface_get_data(raster);
    const int stride = cairo_image_surface_get_stride(raster);
    const auto& free = world.free_cells();
    const auto& seen = world.seen_cells();
    // Cells whose centres lie inside a solid polygon or circle get the floor colour: the
    // shape is drawn over them, and the part of the cell outside it shows floor, not rock.
    std::vector<std::uint8_t> under_solid(g.size(), 0);
    for (const auto* list : {&sc.walls, &sc.obstacles})
      for (const auto& shape : *list) {
        if (std::holds_alternative<Chain>(shape)) continue;
        const Aabb b = BoundsOf(shape);
        for (int y = std::max(0, g.CellY(b.lo.y)); y <= std::min(g.ny - 1, g.CellY(b.hi.y)); ++y)
          for (int x = std::max(0, g.CellX(b.lo.x)); x <= std::min(g.nx - 1, g.CellX(b.hi.x)); ++x)
            if (PointInShape(shape, g.Center(x, y))) under_solid[g.Index(x, y)] = 1;
      }
    const RiskModel& risk = world.params().terrain_sensor.risk;
    const bool same_grid = log && log->coverage_grid.nx == g.nx && log->coverage_grid.ny == g.ny;
    // At a moment, the coverage then: replayed from the sampled poses, one true scan each, as
    // the simulator covers (with the default sensor parameters).
    std::vector<std::uint8_t> covered_then;
    if (log && options.at_s >= 0.0) {
      const CoverageMap cov = ReplayCoverage(world, *log, options.at_s);
      covered_then.assign(g.size(), 0);
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x) covered_then[g.Index(x, y)] = cov.Covered(x, y) ? 1 : 0;
    }
    for (int y = 0; y < g.ny; ++y) {
      auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
      for (int x = 0; x < g.nx; ++x) {
        const std::size_t i = g.Index(x, y);
        const Vec2 c = g.Center(x, y);
        Rgb color = kSolid;
        if (free[i] || seen[i]) {
          color = world.terrain().IsLethal(c) ? kLethal : RiskColor(TrueRisk(world.terrain().FeaturesAt(c), risk));
          if (!free[i]) color = Mix(color, kUnreachable, 0.6);  // seen through a fence, unreachable
          if (!covered_then.empty() ? covered_then[i] != 0 : same_grid && log->covered[i] != 0) color = Mix(color, kCovered, 0.45);
        } else if (under_solid[i]) {
          color = kFree;
        }
        row[x] = Pack(color);
      }
    }
    cairo_surface_mark_dirty(raster);
  }

  auto draw = [&](cairo_surface_t* surface) {
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    cairo_save(cr);
    cairo_rectangle(cr, margin, margin + title_h, map_w, map_h);
    cairo_clip(cr);
    cairo_translate(cr, margin, margin + title_h + map_h);
    cairo_scale(cr, scale, -scale);
    cairo_translate(cr, -view_lo.x, -view_lo.y);
    // Raster: cell (x, y) covers [origin + x res, origin + (x+1) res] in world units.
    cairo_save(cr);
    cairo_translate(cr, g.origin.x, g.origin.y);
    cairo_scale(cr, g.resolution_m, g.resolution_m);
    cairo_set_source_surface(cr, raster, 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_rectangle(cr, 0, 0, g.nx, g.ny);
    cairo_fill(cr);
    cairo_restore(cr);

    for (const auto& s : sc.walls) DrawSolid(cr, s, px);
    for (const auto& s : sc.obstacles) DrawSolid(cr, s, px);
    cairo_set_line_width(cr, 2.0 * px);
    SetColor(cr, kWall);
    cairo_rectangle(cr, sc.bounds_min.x, sc.bounds_min.y, sc.bounds_max.x - sc.bounds_min.x, sc.bounds_max.y - sc.bounds_min.y);
    cairo_stroke(cr);
    const double dash[] = {6.0 * px, 4.0 * px};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, 3.0 * px);
    for (const auto& s : sc.fences) {
      SetColor(cr, kFence);
      TraceShape(cr, s);
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);

    // A frontier: a yellow square with a dark rim.
    auto frontier_mark = [&](Vec2 q) {
      const double r = 5.0 * px;
      cairo_rectangle(cr, q.x - r, q.y - r, 2 * r, 2 * r);
      SetColor(cr, kFrontier);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.3, 0.25, 0);
      cairo_set_line_width(cr, 1.0 * px);
      cairo_stroke(cr);
    };
    // The decision at the chosen moment, if any.
    const nlohmann::json* at = nullptr;
    if (log && options.at_s >= 0.0)
      for (const auto& rec : log->extra)
        if (rec.value("type", "") == "decision" && rec.contains("t") && rec["t"].is_number() && rec["t"].get<double>() <= options.at_s)
          at = &rec;
    const bool frontiers_at = at && at->contains("frontiers") && (*at)["frontiers"].is_array();
    // Planner overlays (the final global IRM, the last plan), drawn under the path; at a moment,
    // that moment's frontiers replace the final ones.
    if (log) {
      for (const auto& rec : log->extra) {
        if (rec.value("type", "") != "overlay" || !rec.contains("points")) continue;
        const std::string style = rec.value("style", "");
        std::vector<Vec2> pts;
        for (const auto& p : rec["points"])
          if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number()) pts.push_back({p[0].get<double>(), p[1].get<double>()});
        // At a moment the final graph would show the future: only that moment's frontiers and plans.
        if (pts.empty() || (options.at_s >= 0.0 && style != "frontier") || (style == "frontier" && frontiers_at)) continue;
        if (style == "breadcrumb" || style == "frontier") {
          for (const Vec2 q : pts) {
            const double r = 3.0 * px;
            if (style == "frontier") {
              frontier_mark(q);
            } else {
              cairo_new_sub_path(cr);
              cairo_arc(cr, q.x, q.y, r, 0, 2 * std::numbers::pi);
              SetColor(cr, kBreadcrumb);
              cairo_fill(cr);
            }
          }
          continue;
        }
        const bool edge = style == "graph_edge" || style == "graph_edge_grid";
        SetColor(cr, edge ? kGraphEdge : style == "local_plan" ? kLocalPolicy : kAstar, style == "graph_edge_grid" ? 0.35 : edge ? 0.7 : 1.0);
        cairo_set_line_width(cr, (edge ? 1.0 : 3.0) * px);
        const double dots[] = {2.0 * px, 3.0 * px};
        if (style == "graph_edge_grid") cairo_set_dash(cr, dots, 2, 0);  // its real path goes round walls
        TracePoints(cr, pts, false);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
      }
    }
    // At a moment: that decision's plans. Local policy route and x_A* in cyan, global in orange,
    // x_kino of each as dots.
    if (frontiers_at) {
      for (const auto& q : (*at)["frontiers"]) {
        if (!q.is_array() || q.size() < 2 || !q[0].is_number() || !q[1].is_number()) continue;
        frontier_mark({q[0].get<double>(), q[1].get<double>()});
      }
    }
    {
      if (at) {
        for (const char* which : {"local", "global"}) {
          if (!at->contains(which) || !(*at)[which].is_object()) continue;
          const auto& e = (*at)[which];
          const Rgb color = std::string(which) == "local" ? kLocalPolicy : kGlobalPolicy;
          auto points = [&](const char* key) {
            std::vector<Vec2> pts;
            if (e.contains(key) && e[key].is_array())
              for (const auto& p : e[key])
                if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number()) pts.push_back({p[0].get<double>(), p[1].get<double>()});
            return pts;
          };
          const auto route = points("route"), astar = points("astar"), kino = points("kino");
          const double route_dash[] = {4.0 * px, 3.0 * px};
          if (route.size() > 1) {
            cairo_set_dash(cr, route_dash, 2, 0);
            SetColor(cr, color, 0.8);
            cairo_set_line_width(cr, 2.0 * px);
            TracePoints(cr, route, false);
            cairo_stroke(cr);
            cairo_set_dash(cr, nullptr, 0, 0);
          }
          if (astar.size() > 1) {
            SetColor(cr, color);
            cairo_set_line_width(cr, 3.5 * px);
            TracePoints(cr, astar, false);
            cairo_stroke(cr);
          }
          for (const Vec2 q : kino) {
            cairo_new_sub_path(cr);
            cairo_arc(cr, q.x, q.y, 3.0 * px, 0, 2 * std::numbers::pi);
            SetColor(cr, kAstar);
            cairo_fill(cr);
          }
        }
      }
    }
    if (log && !log->samples.empty()) {
      // The path, coloured by the policy active at each moment when the log has decisions.
      std::vector<std::pair<double, std::string>> decisions;
      for (const auto& rec : log->extra)
        if (rec.value("type", "") == "decision" && rec.contains("t") && rec["t"].is_number())
          decisions.emplace_back(rec["t"].get<double>(), rec.value("chosen", ""));
      cairo_set_line_width(cr, 2.0 * px);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      std::size_t di = 0;
      std::size_t last = log->samples.size() - 1;
      if (options.at_s >= 0.0)
        while (last > 0 && log->samples[last].time_s > options.at_s) --last;
      for (std::size_t i = 1; i <= last; ++i) {
        const auto& a = log->samples[i - 1];
        const auto& b = log->samples[i];
        while (di + 1 < decisions.size() && decisions[di + 1].first <= a.time_s) ++di;
        Rgb color = kPath;
        if (!decisions.empty() && decisions[di].first <= a.time_s) {
          if (decisions[di].second == "local") color = kLocalPolicy;
          else if (decisions[di].second == "global") color = kGlobalPolicy;
        }
        SetColor(cr, color, 0.9);
        cairo_move_to(cr, a.truth.x, a.truth.y);
        cairo_line_to(cr, b.truth.x, b.truth.y);
        cairo_stroke(cr);
      }
      // The robot's footprint where the episode ended (or at the moment drawn).
      const Pose2 end = log->samples[last].truth;
      const OrientedBox box = world.Footprint(end);
      SetColor(cr, kPath);
      TracePoints(cr, box.Corners(), true);
      cairo_fill(cr);
    }
    // Start: a triangle pointing along the start heading.
    {
      const Pose2 st = sc.start;
      const double r = 14 * px, c = std::cos(st.theta), s = std::sin(st.theta);
      SetColor(cr, kStart);
      cairo_move_to(cr, st.x + r * c, st.y + r * s);
      cairo_line_to(cr, st.x + r * std::cos(st.theta + 2.5), st.y + r * std::sin(st.theta + 2.5));
      cairo_line_to(cr, st.x + r * std::cos(st.theta - 2.5), st.y + r * std::sin(st.theta - 2.5));
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    if (log) {
      for (const Event& e : log->events) {
        const double r = 11 * px;
        if (e.kind == EventKind::kCollision) {
          cairo_set_source_rgb(cr, 0.95, 0.1, 0.1);
          cairo_new_sub_path(cr);
          cairo_arc(cr, e.where.x, e.where.y, r, 0, 2 * std::numbers::pi);
          cairo_fill(cr);
          cairo_set_source_rgb(cr, 1, 1, 1);
          cairo_set_line_width(cr, 2.5 * px);
          const double k = r * 0.55;
          cairo_move_to(cr, e.where.x - k, e.where.y - k);
          cairo_line_to(cr, e.where.x + k, e.where.y + k);
          cairo_move_to(cr, e.where.x - k, e.where.y + k);
          cairo_line_to(cr, e.where.x + k, e.where.y - k);
          cairo_stroke(cr);
        } else {
          SetColor(cr, kLethal);
          cairo_new_sub_path(cr);
          cairo_arc(cr, e.where.x, e.where.y, r * 1.2, 0, 2 * std::numbers::pi);
          cairo_fill(cr);
          cairo_set_source_rgb(cr, 1, 0.85, 0);
          cairo_new_sub_path(cr);
          cairo_arc(cr, e.where.x, e.where.y, r * 0.5, 0, 2 * std::numbers::pi);
          cairo_fill(cr);
        }
      }
    }
    cairo_restore(cr);

    // Title and legend in pixel coordinates.
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 18);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    std::string title = options.title.empty() ? sc.name : options.title;
    char buf[256];
    if (log && !log->samples.empty()) {
      const TrajectorySample* last_p = &log->samples.back();
      if (options.at_s >= 0.0)
        for (const auto& smp : log->samples)
          if (smp.time_s <= options.at_s) last_p = &smp;
      const auto& last = *last_p;
      int collisions = 0, hazards = 0;
      for (const Event& e : log->events)
        if (options.at_s < 0.0 || e.time_s <= options.at_s) (e.kind == EventKind::kCollision ? collisions : hazards)++;
      std::snprintf(buf, sizeof buf, "  seed %llu  |  %.0f s  |  covered %.0f m2  |  %d collision%s, %d hazard%s",
                    static_cast<unsigned long long>(log->seed), last.time_s, last.covered_m2, collisions,
                    collisions == 1 ? "" : "s", hazards, hazards == 1 ? "" : "s");
      title += buf;
    } else {
      std::snprintf(buf, sizeof buf, "  |  %.0f x %.0f m  |  free %.0f m2", size.x, size.y, world.FreeAreaM2());
      title += buf;
    }
    cairo_move_to(cr, margin, margin + 22);
    cairo_show_text(cr, title.c_str());
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 13);
    const double ly = margin + title_h + map_h + 12;
    double lx = margin;
    Legend(cr, lx, ly, kWall, "wall / obstacle"); lx += 140;
    Legend(cr, lx, ly, kFence, "fence (seen through)", true); lx += 170;
    Legend(cr, lx, ly, Mix(kFree, kUnreachable, 0.6), "behind a fence"); lx += 130;
    Legend(cr, lx, ly, RiskColor(0.6), "terrain risk"); lx += 120;
    Legend(cr, lx, ly, kLethal, "drop-off"); lx += 100;
    Legend(cr, lx, ly, Mix(kFree, kCovered, 0.45), "covered"); lx += 100;
    bool planner_log = false;
    if (log)
      for (const auto& rec : log->extra) planner_log = planner_log || rec.value("type", "") == "decision";
    if (planner_log) {
      Legend(cr, lx, ly, kLocalPolicy, "path: local", true); lx += 110;
      Legend(cr, lx, ly, kGlobalPolicy, "path: global", true); lx += 115;
      Legend(cr, lx, ly, kGraphEdge, "global IRM", true); lx += 105;
      Legend(cr, lx, ly, kFrontier, "frontier"); lx += 85;
      Legend(cr, lx, ly, kAstar, "last x_A*", true); lx += 95;
    } else {
      Legend(cr, lx, ly, kPath, "path", true); lx += 80;
    }
    Legend(cr, lx, ly, kStart, "start"); lx += 80;
    Legend(cr, lx, ly, {0.95, 0.1, 0.1}, "collision"); lx += 100;
    Legend(cr, lx, ly, kLethal, "hazard");
    cairo_destroy(cr);
  };

  WriteFileAtomicVia(out_path, [&](const std::string& tmp) {
    cairo_status_t status;
    if (ext == ".png") {
      cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
      draw(surface);
      status = cairo_surface_write_to_png(surface, tmp.c_str());
      cairo_surface_destroy(surface);
    } else {
      cairo_surface_t* surface = cairo_svg_surface_create(tmp.c_str(), width, height);
      draw(surface);
      cairo_surface_finish(surface);
      status = cairo_surface_status(surface);
      cairo_surface_destroy(surface);
    }
    if (status != CAIRO_STATUS_SUCCESS)
      throw InputError(out_path, "", "", std::string("cannot write the picture: ") + cairo_status_to_string(status));
  });
  cairo_surface_destroy(raster);
}

}  // namespace mldm::sim
