// The cave family (docs/SIMULATOR.md): irregular chambers joined by meandering passages of
// varying width, carved on a raster whose boundary becomes closed chains (sim/contours.h);
// deterministic in the seed, all free floor connected and wide enough for the robot.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/contours.h"
#include "sim/generator_kit.h"

namespace mldm::sim {

using namespace generators;

namespace {

constexpr double kCaveCell_m = 0.25;

// A chamber: a star-shaped blob whose boundary radius is perturbed by angular harmonics.
struct Chamber {
  Vec2 center;
  double radius_m = 0.0;
  std::array<double, 4> amplitude{};  // relative, for harmonics 2..5
  std::array<double, 4> phase{};

  double RadiusAt(double angle) const {
    double scale = 1.0;
    for (std::size_t k = 0; k < amplitude.size(); ++k)
      scale += amplitude[k] * std::cos(static_cast<double>(k + 2) * angle + phase[k]);
    return radius_m * scale;
  }
  double MaxRadius() const {
    double scale = 1.0;
    for (double a : amplitude) scale += a;
    return radius_m * scale;
  }
  // How far p lies inside the chamber (negative outside), measured along the ray from the centre.
  double Clearance(Vec2 p) const {
    const Vec2 d = p - center;
    return RadiusAt(std::atan2(d.y, d.x)) - Norm(d);
  }
};

// A passage: a polyline whose width varies linearly between its vertices.
struct Passage {
  std::vector<Vec2> points;
  std::vector<double> width_m;

  static double SegmentClearance(Vec2 p, Vec2 a, Vec2 b, double width_a, double width_b) {
    const Vec2 e = b - a;
    const double len2 = Dot(e, e);
    const double t = len2 > 0.0 ? std::clamp(Dot(p - a, e) / len2, 0.0, 1.0) : 0.0;
    const double half_width = 0.5 * (width_a + t * (width_b - width_a));
    return half_width - Norm(p - (a + e * t));
  }
  double Clearance(Vec2 p) const {
    double best = -INFINITY;
    for (std::size_t i = 0; i + 1 < points.size(); ++i)
      best = std::max(best, SegmentClearance(p, points[i], points[i + 1], width_m[i], width_m[i + 1]));
    return best;
  }
};

// A polyline from a to b, meandered by midpoint displacement: each level moves every
// segment's midpoint sideways by up to `amplitude` times the segment's length.
std::vector<Vec2> Meander(Vec2 a, Vec2 b, int levels, double amplitude, Rng& rng) {
  std::vector<Vec2> points{a, b};
  for (int level = 0; level < levels; ++level) {
    std::vector<Vec2> finer{points.front()};
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Vec2 e = points[i + 1] - points[i];
      const Vec2 normal{-e.y, e.x};
      finer.push_back(points[i] + e * 0.5 + normal * (amplitude * rng.Uniform(-1.0, 1.0)));
      finer.push_back(points[i + 1]);
    }
    points = std::move(finer);
  }
  return points;
}

// The cave's raster: a value per cell centre, positive inside carved space (the clearance).

// The cave's raster: a value per cell centre, positive inside carved space (the clearance).
struct CaveRaster : ContourRaster {
  explicit CaveRaster(double size_m) {
    nx = ny = static_cast<int>(std::ceil(size_m / kCaveCell_m));
    cell_m = kCaveCell_m;
    value.assign(static_cast<std::size_t>(nx) * ny, -1e9);
  }
  int CellOf(double coordinate) const {
    return std::clamp(static_cast<int>(std::floor(coordinate / kCaveCell_m)), 0, nx - 1);
  }
  // Raises every cell in the box [lo, hi] to clearance(p) where that is larger.
  template <class F>
  void Carve(Vec2 lo, Vec2 hi, F&& clearance) {
    const int i0 = CellOf(lo.x), i1 = CellOf(hi.x), j0 = CellOf(lo.y), j1 = CellOf(hi.y);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        double& v = value[Index(i, j)];
        v = std::max(v, clearance(Center(i, j)));
      }
  }
};

Polygon ConvexBlob(Vec2 center, double radius_m, int n, Rng& rng) {
  const double spacing = 2.0 * kPi / n;
  const double start = rng.Uniform(0.0, 2.0 * kPi);
  const double squash = rng.Uniform(0.7, 1.0);
  const double axis = rng.Uniform(0.0, kPi);
  const double ca = std::cos(axis), sa = std::sin(axis);
  std::vector<Vec2> points;
  for (int k = 0; k < n; ++k) {
    const double angle = start + spacing * (k + rng.Uniform(-0.3, 0.3));
    Vec2 local = Rotate({radius_m * std::cos(angle), radius_m * std::sin(angle)}, ca, -sa);
    local.y *= squash;
    points.push_back(center + Rotate(local, ca, sa));
  }
  return CounterClockwise(std::move(points));
}


}  // namespace

ScenarioSpec GenerateCave(const GeneratorSpec& gen, const std::string& file) {
  const Params params(gen, file);
  params.node().AllowOnly({"size_m", "chambers", "chamber_min_m", "chamber_max_m", "extra_links", "passage_min_m",
                           "passage_max_m", "spurs", "rocks", "slopes", "rough_patches", "dropoffs"});
  const double size_m = params.Real("size_m", 160.0, 60.0, 400.0);
  const int chamber_count = params.Count("chambers", 22, 2, 200);
  const double chamber_min_m = params.Real("chamber_min_m", 7.0, 3.0, 40.0);
  const double chamber_max_m = params.Real("chamber_max_m", 13.0, 3.0, 40.0);
  const int extra_links = params.Count("extra_links", 3, 0, 200);
  const double passage_min_m = params.Real("passage_min_m", 1.6, 1.6, 10.0);
  const double passage_max_m = params.Real("passage_max_m", 4.5, 1.6, 10.0);
  const int spur_count = params.Count("spurs", 8, 0, 100);
  const int rock_count = params.Count("rocks", 20, 0, 500);
  const int slope_count = params.Count("slopes", 10, 0, 500);
  const int rough_count = params.Count("rough_patches", 12, 0, 500);
  const int dropoff_count = params.Count("dropoffs", 5, 0, 100);
  params.RequireOrdered("chamber_min_m", chamber_min_m, "chamber_max_m", chamber_max_m,
                        "chamber_min_m must not exceed chamber_max_m");
  params.RequireOrdered("passage_min_m", passage_min_m, "passage_max_m", passage_max_m,
                        "passage_min_m must not exceed passage_max_m");
  params.RequireOrdered("chamber_max_m", 4.0 * chamber_max_m + 20.0, "size_m", size_m,
                        "size_m must be at least 4 * chamber_max_m + 20");

  Rng rng(gen.seed, "cave");
  constexpr double kEdgeMargin_m = 3.0;  // solid rock between the carved space and the bounds
  // Harmonic k has a relative amplitude of at most kHarmonicScale / k: the boundary radius
  // stays within 31 % of the mean, so every chamber is a wide star-shaped blob.
  constexpr double kHarmonicScale = 0.24;

  // Chambers on a jittered grid of slots (spread over the whole cave), radius drawn per
  // chamber; a candidate keeps a 3 m rock gap to earlier chambers when it can.
  const int slots_per_side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(chamber_count))));
  const double slot_m = (size_m - 2.0 * kEdgeMargin_m) / slots_per_side;
  std::vector<int> slots(static_cast<std::size_t>(slots_per_side * slots_per_side));
  for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = static_cast<int>(k);
  Shuffle(slots, rng);
  std::vector<Chamber> chambers;
  for (int k = 0; k < chamber_count; ++k) {
    Chamber chamber;
    chamber.radius_m = rng.Uniform(chamber_min_m, chamber_max_m);
    for (std::size_t h = 0; h < chamber.amplitude.size(); ++h) {
      chamber.amplitude[h] = rng.Uniform(0.0, kHarmonicScale) / static_cast<double>(h + 2);
      chamber.phase[h] = rng.Uniform(0.0, 2.0 * kPi);
    }
    const double reach_m = chamber.MaxRadius() + kEdgeMargin_m + 1.0;
    const Vec2 slot_center{kEdgeMargin_m + (slots[k] % slots_per_side + 0.5) * slot_m,
                           kEdgeMargin_m + (slots[k] / slots_per_side + 0.5) * slot_m};
    double best_gap_m = -INFINITY;
    for (int attempt = 0; attempt < 30 && best_gap_m < 3.0; ++attempt) {
      Vec2 c = slot_center + Vec2{rng.Uniform(-0.35, 0.35), rng.Uniform(-0.35, 0.35)} * slot_m;
      c = {std::clamp(c.x, reach_m, size_m - reach_m), std::clamp(c.y, reach_m, size_m - reach_m)};
      double gap_m = INFINITY;
      for (const Chamber& other : chambers) gap_m = std::min(gap_m, Norm(c - other.center) - other.radius_m - chamber.radius_m);
      if (gap_m > best_gap_m) {
        best_gap_m = gap_m;
        chamber.center = c;
      }
    }
    chambers.push_back(chamber);
  }

  // Passages: a random spanning tree over the chambers (Kruskal on distances scaled by a random
  // factor, so mostly near neighbours) plus a few extra links between near chambers (loops).
  struct Link {
    std::size_t a, b;
    double weight;
  };
  std::vector<Link> links;
  for (std::size_t a = 0; a < chambers.size(); ++a)
    for (std::size_t b = a + 1; b < chambers.size(); ++b)
      links.push_back({a, b, Norm(chambers[a].center - chambers[b].center) * rng.Uniform(0.85, 1.2)});
  std::stable_sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.weight < y.weight; });
  DisjointSets joined(chambers.size());
  std::vector<Link> chosen, spare;
  for (const Link& link : links) {
    if (joined.Unite(link.a, link.b)) chosen.push_back(link);
    else if (link.weight < 1.6 * slot_m) spare.push_back(link);
  }
  Shuffle(spare, rng);
  for (int k = 0; k < extra_links && k < static_cast<int>(spare.size()); ++k) chosen.push_back(spare[k]);

  const double vertex_margin_m = kEdgeMargin_m + 0.5 * passage_max_m + 1.0;
  auto clamp_inside = [&](Vec2 p) {
    return Vec2{std::clamp(p.x, vertex_margin_m, size_m - vertex_margin_m),
                std::clamp(p.y, vertex_margin_m, size_m - vertex_margin_m)};
  };
  std::vector<Passage> passages;
  for (const Link& link : chosen) {
    Passage passage;
    passage.points = Meander(chambers[link.a].center, chambers[link.b].center, 4, 0.22, rng);
    for (Vec2& p : passage.points) p = clamp_inside(p);
    // Width: four random control values interpolated along the passage; one passage in
    // three is pinched to the minimum width near its middle (a narrow passage).
    std::array<double, 4> control{};
    for (double& w : control) w = rng.Uniform(passage_min_m, passage_max_m);
    if (rng.Bernoulli(0.35)) control[1 + rng.Below(2)] = passage_min_m;
    const std::size_t count = passage.points.size();
    for (std::size_t k = 0; k < count; ++k) {
      const double s = 3.0 * static_cast<double>(k) / static_cast<double>(count - 1);
      const std::size_t seg = std::min<std::size_t>(static_cast<std::size_t>(s), 2);
      const double t = s - static_cast<double>(seg);
      passage.width_m.push_back(control[seg] + t * (control[seg + 1] - control[seg]));
    }
    passages.push_back(std::move(passage));
  }

  // Dead-end spurs 8-20 m long leaving a chamber; a spur is kept only where, once outside its
  // chamber, it stays at least 1 m clear of all other carved space (so it really ends).
  for (int spur = 0, attempt = 0; spur < spur_count && attempt < 40 * spur_count; ++attempt) {
    const std::size_t origin = rng.Below(chambers.size());
    const Chamber& home = chambers[origin];
    const double angle = rng.Uniform(-kPi, kPi);
    const Vec2 dir{std::cos(angle), std::sin(angle)};
    const double length_m = rng.Uniform(8.0, 20.0);
    const double rim_m = home.RadiusAt(angle);
    Passage candidate;
    candidate.points = Meander(home.center + dir * (0.5 * rim_m), home.center + dir * (rim_m + length_m), 3, 0.15, rng);
    const double width0 = rng.Uniform(passage_min_m, passage_max_m);
    const double width1 = rng.Uniform(passage_min_m, 0.5 * (passage_min_m + passage_max_m));
    for (std::size_t k = 0; k < candidate.points.size(); ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(candidate.points.size() - 1);
      candidate.width_m.push_back(width0 + t * (width1 - width0));
    }
    bool ok = true, outside = false;
    for (std::size_t k = 0; ok && k + 1 < candidate.points.size(); ++k) {
      const Vec2 a = candidate.points[k], b = candidate.points[k + 1];
      const int samples = std::max(1, static_cast<int>(std::ceil(Norm(b - a) / 0.5)));
      for (int s = 0; ok && s <= samples; ++s) {
        const double t = static_cast<double>(s) / samples;
        const Vec2 p = a + (b - a) * t;
        const double half_width = 0.5 * (candidate.width_m[k] + t * (candidate.width_m[k + 1] - candidate.width_m[k]));
        if (p.x < vertex_margin_m || p.y < vertex_margin_m || p.x > size_m - vertex_margin_m ||
            p.y > size_m - vertex_margin_m) {
          ok = false;
          break;
        }
        const double home_clearance = home.Clearance(p) + half_width;
        if (!outside) {
          outside = home_clearance < -1.0;
          if (!outside) continue;
        }
        if (home_clearance >= -1.0) ok = false;
        for (std::size_t c = 0; ok && c < chambers.size(); ++c)
          if (c != origin && chambers[c].Clearance(p) + half_width >= -1.0) ok = false;
        for (std::size_t q = 0; ok && q < passages.size(); ++q)
          if (passages[q].Clearance(p) + half_width >= -1.0) ok = false;
      }
    }
    if (!ok || !outside) continue;
    passages.push_back(std::move(candidate));
    ++spur;
  }

  // Carve the raster. Boxes are padded by a cell so that every solid neighbour of a free
  // cell has its true (negative) clearance for the contour interpolation.
  CaveRaster raster(size_m);
  for (const Chamber& chamber : chambers) {
    const double reach_m = chamber.MaxRadius() + 2.0 * kCaveCell_m;
    raster.Carve(chamber.center - Vec2{reach_m, reach_m}, chamber.center + Vec2{reach_m, reach_m},
                 [&](Vec2 p) { return chamber.Clearance(p); });
  }
  for (const Passage& passage : passages)
    for (std::size_t k = 0; k + 1 < passage.points.size(); ++k) {
      const Vec2 a = passage.points[k], b = passage.points[k + 1];
      const double wa = passage.width_m[k], wb = passage.width_m[k + 1];
      const double reach_m = 0.5 * std::max(wa, wb) + 2.0 * kCaveCell_m;
      raster.Carve({std::min(a.x, b.x) - reach_m, std::min(a.y, b.y) - reach_m},
                   {std::max(a.x, b.x) + reach_m, std::max(a.y, b.y) + reach_m},
                   [&](Vec2 p) { return Passage::SegmentClearance(p, a, b, wa, wb); });
    }

  // Keep only the free cells connected (4-neighbours) to the start, the centre of chamber 0;
  // the rest becomes rock.
  const Vec2 start = chambers[0].center;
  const int n = raster.nx;
  std::vector<char> kept(raster.value.size(), 0);
  std::vector<std::size_t> kept_cells;
  {
    const std::size_t seed_cell = raster.Index(raster.CellOf(start.x), raster.CellOf(start.y));
    std::vector<std::size_t> stack{seed_cell};
    kept[seed_cell] = 1;
    while (!stack.empty()) {
      const std::size_t cell = stack.back();
      stack.pop_back();
      kept_cells.push_back(cell);
      const int i = static_cast<int>(cell % n), j = static_cast<int>(cell / n);
      const std::array<std::pair<int, int>, 4> around{{{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}}};
      for (const auto& [ni, nj] : around) {
        if (ni < 0 || nj < 0 || ni >= n || nj >= n) continue;
        const std::size_t other = raster.Index(ni, nj);
        if (kept[other] || raster.value[other] <= 0.0) continue;
        kept[other] = 1;
        stack.push_back(other);
      }
    }
    for (std::size_t k = 0; k < raster.value.size(); ++k)
      if (!kept[k] && raster.value[k] > 0.0) raster.value[k] = -0.01;
    std::sort(kept_cells.begin(), kept_cells.end());  // a stable order for sampling
  }
  double free_area_m2 = static_cast<double>(kept_cells.size()) * kCaveCell_m * kCaveCell_m;

  ScenarioSpec spec;
  spec.name = "cave";
  spec.bounds_min = {0.0, 0.0};
  spec.bounds_max = {size_m, size_m};
  spec.start = {start.x, start.y, WrapAngle(rng.Uniform(-kPi, kPi))};

  {  // The free region's boundary as closed chains: simplified where that keeps every loop
     // simple and apart from the others, else less simplified, down to the raw raster contour.
    std::vector<std::vector<Vec2>> loops = TraceWallLoops(raster, {0.0, 0.0}, {size_m, size_m});
    for (auto& loop : loops) spec.walls.push_back(Chain{std::move(loop), true});
  }

  // A disc is clear when every cell centre within it is kept free space.
  auto disc_is_free = [&](Vec2 c, double radius_m) {
    const int i0 = raster.CellOf(c.x - radius_m), i1 = raster.CellOf(c.x + radius_m);
    const int j0 = raster.CellOf(c.y - radius_m), j1 = raster.CellOf(c.y + radius_m);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (Norm(raster.Center(i, j) - c) <= radius_m && !kept[raster.Index(i, j)]) return false;
    return true;
  };
  auto sample_free_point = [&]() {
    const std::size_t cell = kept_cells[rng.Below(kept_cells.size())];
    return raster.Center(static_cast<int>(cell % n), static_cast<int>(cell / n));
  };

  // Slopes (circles) and rough patches (convex blobs) on free floor, none over the start.
  for (int k = 0, attempt = 0; k < slope_count && attempt < 20 * slope_count; ++attempt) {
    const Vec2 c = sample_free_point();
    const double radius_m = rng.Uniform(2.0, 6.0);
    const double slope_rad = rng.Uniform(0.1, 0.4);
    if (Norm(c - start) < radius_m + 1.0) continue;
    TerrainRegion region{Circle{c, radius_m}, {}, false};
    region.features.slope_rad = slope_rad;
    spec.terrain.push_back(std::move(region));
    ++k;
  }
  for (int k = 0, attempt = 0; k < rough_count && attempt < 20 * rough_count; ++attempt) {
    const Vec2 c = sample_free_point();
    const double radius_m = rng.Uniform(1.5, 4.0);
    const double roughness_m = rng.Uniform(0.03, 0.12);
    const int corners = 5 + static_cast<int>(rng.Below(3));
    Polygon patch = ConvexBlob(c, radius_m, corners, rng);
    if (Norm(c - start) < radius_m + 1.0) continue;
    TerrainRegion region{std::move(patch), {}, false};
    region.features.roughness_m = roughness_m;
    spec.terrain.push_back(std::move(region));
    ++k;
  }

  // Drop-offs: bands a few m2 in size along a chamber's rim, reaching from 1-1.8 m inside
  // the wall into the rock. Chambers are star-shaped about their centres, so the floor behind
  // such a band is the band itself and nothing is cut off; the band keeps 1 m from every
  // passage and every other chamber, and 3 m from the start.
  struct DropOff {
    Vec2 center;
    double radius_m;
  };
  std::vector<DropOff> dropoffs;
  for (int attempt = 0; static_cast<int>(dropoffs.size()) < dropoff_count && attempt < 60 * dropoff_count;
       ++attempt) {
    const std::size_t home = rng.Below(chambers.size());
    const Chamber& chamber = chambers[home];
    const double angle = rng.Uniform(-kPi, kPi);
    const double arc_m = rng.Uniform(1.8, 3.2);
    const double depth_m = rng.Uniform(1.0, 1.8);
    const double half_angle = 0.5 * arc_m / chamber.RadiusAt(angle);
    std::vector<Vec2> outer, inner, rim;
    for (int s = -1; s <= 1; ++s) {
      const double a = angle + s * half_angle;
      const Vec2 u{std::cos(a), std::sin(a)};
      const double r = chamber.RadiusAt(a);
      outer.push_back(chamber.center + u * (r + 0.6));
      inner.push_back(chamber.center + u * (r - depth_m));
      rim.push_back(chamber.center + u * r);
    }
    bool ok = chamber.RadiusAt(angle) - depth_m > 0.5 * chamber.RadiusAt(angle);
    std::vector<Vec2> probes = outer;
    probes.insert(probes.end(), inner.begin(), inner.end());
    probes.insert(probes.end(), rim.begin(), rim.end());
    Vec2 centroid{};
    for (Vec2 p : probes) centroid += p * (1.0 / static_cast<double>(probes.size()));
    for (Vec2 p : probes) {
      if (!ok) break;
      if (Norm(p - start) < 3.5) ok = false;
      for (std::size_t c = 0; ok && c < chambers.size(); ++c)
        if (c != home && chambers[c].Clearance(p) >= -1.0) ok = false;
      for (std::size_t q = 0; ok && q < passages.size(); ++q)
        if (passages[q].Clearance(p) >= -1.0) ok = false;
    }
    double radius_m = 0.0;
    for (Vec2 p : probes) radius_m = std::max(radius_m, Norm(p - centroid));
    for (const DropOff& other : dropoffs)
      if (Norm(other.center - centroid) < other.radius_m + radius_m + 2.0) ok = false;
    if (!ok) continue;
    dropoffs.push_back({centroid, radius_m});
    TerrainRegion region{CounterClockwise({outer[0], outer[1], outer[2], inner[2], inner[1], inner[0]}), {}, true};
    region.features.step_m = kDropOffStep_m;
    spec.terrain.push_back(std::move(region));  // after slopes and rough patches: painted last
  }

  // Rocks in chambers, each with 1.5 m of free floor all around it (to the walls, to other
  // rocks and to drop-offs) and 3 m from the start. The disc test adds 0.35 m for the raster
  // and the contour simplification.
  constexpr double kRockClearance_m = 1.5;
  struct Rock {
    Vec2 center;
    double radius_m;
  };
  std::vector<Rock> rocks;
  for (int attempt = 0; static_cast<int>(rocks.size()) < rock_count && attempt < 30 * rock_count; ++attempt) {
    const Chamber& chamber = chambers[rng.Below(chambers.size())];
    const double angle = rng.Uniform(-kPi, kPi);
    const Vec2 c = chamber.center + Vec2{std::cos(angle), std::sin(angle)} *
                                        (rng.Uniform(0.0, 0.75) * chamber.RadiusAt(angle));
    const double radius_m = rng.Uniform(0.4, 1.0);
    const int corners = 5 + static_cast<int>(rng.Below(3));
    Polygon rock = ConvexBlob(c, radius_m, corners, rng);
    bool ok = Norm(c - start) >= radius_m + 3.0 && disc_is_free(c, radius_m + kRockClearance_m + 0.35);
    for (const Rock& other : rocks)
      ok = ok && Norm(other.center - c) >= other.radius_m + radius_m + kRockClearance_m + 0.1;
    for (const DropOff& d : dropoffs) ok = ok && Norm(d.center - c) >= d.radius_m + radius_m + kRockClearance_m;
    if (!ok) continue;
    rocks.push_back({c, radius_m});
    free_area_m2 -= PolygonArea(rock.points);
    spec.obstacles.push_back(std::move(rock));
  }

  spec.terrain_resolution_m = kTerrainResolution_m;
  spec.terrain_default = {0.0, 0.0, 0.02};  // natural rock floor: slightly rough everywhere
  spec.stated_free_area_m2 = free_area_m2;
  return spec;
}

}  // namespace mldm::sim
