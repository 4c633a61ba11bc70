#include "sim/contours.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace mldm::sim {

std::vector<std::vector<Vec2>> TraceContours(const ContourRaster& raster) {
  const int n = raster.nx, ny = raster.ny;
  auto free_at = [&](int i, int j) { return raster.value[raster.Index(i, j)] > 0.0; };
  // Edge ids: 2 * node for the edge to the right of a node, 2 * node + 1 for the edge above it.
  auto horizontal = [n](int i, int j) { return 2 * (j * n + i); };
  auto vertical = [n](int i, int j) { return 2 * (j * n + i) + 1; };
  auto edge_point = [&](int edge) {
    const int node = edge / 2, i = node % n, j = node / n;
    const int i2 = (edge % 2 == 0) ? i + 1 : i, j2 = (edge % 2 == 0) ? j : j + 1;
    const double va = raster.value[raster.Index(i, j)], vb = raster.value[raster.Index(i2, j2)];
    const double t = std::clamp(va / (va - vb), 0.05, 0.95);
    return raster.Center(i, j) + (raster.Center(i2, j2) - raster.Center(i, j)) * t;
  };
  std::vector<int> next(static_cast<std::size_t>(2) * n * ny, -1);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      // Corners counter-clockwise from bottom-left; edge k joins corner k and corner k + 1.
      const std::array<std::pair<int, int>, 4> corner{{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      const std::array<int, 4> edge{horizontal(i, j), vertical(i + 1, j), horizontal(i, j + 1), vertical(i, j)};
      std::array<bool, 4> is_free{};
      int free_count = 0;
      for (int k = 0; k < 4; ++k) {
        is_free[k] = free_at(corner[k].first, corner[k].second);
        free_count += is_free[k] ? 1 : 0;
      }
      if (free_count == 0 || free_count == 4) continue;
      // Corners to cut off: each such corner gets the segment between its two edges.
      std::array<int, 2> cut{-1, -1};
      int cut_count = 0;
      if (free_count == 2 && is_free[0] == is_free[2]) {  // saddle
        double mean = 0.0;
        for (int k = 0; k < 4; ++k) mean += std::max(raster.value[raster.Index(corner[k].first, corner[k].second)], -1.0);
        const bool center_free = mean > 0.0;
        for (int k = 0; k < 4; ++k)
          if (is_free[k] != center_free) cut[cut_count++] = k;
      } else if (free_count == 2) {  // a straight cut: the two edges whose ends differ
        std::array<int, 2> crossing{};
        int m = 0;
        for (int k = 0; k < 4; ++k)
          if (is_free[k] != is_free[(k + 1) % 4]) crossing[m++] = edge[k];
        Vec2 p = edge_point(crossing[0]), q = edge_point(crossing[1]);
        const Vec2 test = raster.Center(i, j);  // corner 0, strictly to one side
        bool forward = (Cross(q - p, test - p) > 0.0) == is_free[0];
        if (forward) next[crossing[0]] = crossing[1];
        else next[crossing[1]] = crossing[0];
        continue;
      } else {  // one corner differs from the other three
        for (int k = 0; k < 4; ++k) {
          int same = 0;
          for (int o = 0; o < 4; ++o) same += is_free[o] == is_free[k] ? 1 : 0;
          if (same == 1) cut[cut_count++] = k;
        }
      }
      for (int c = 0; c < cut_count; ++c) {
        const int k = cut[c];
        const int e1 = edge[k], e2 = edge[(k + 3) % 4];  // the edges meeting at corner k
        const Vec2 p = edge_point(e1), q = edge_point(e2);
        const Vec2 test = raster.Center(corner[k].first, corner[k].second);
        const bool forward = (Cross(q - p, test - p) > 0.0) == is_free[k];
        if (forward) next[e1] = e2;
        else next[e2] = e1;
      }
    }
  std::vector<std::vector<Vec2>> loops;
  std::vector<char> done(next.size(), 0);
  for (std::size_t e0 = 0; e0 < next.size(); ++e0) {
    if (next[e0] < 0 || done[e0]) continue;
    std::vector<Vec2> loop;
    for (int e = static_cast<int>(e0); e >= 0 && !done[e]; e = next[e]) {
      done[e] = 1;
      loop.push_back(edge_point(e));
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}



std::vector<Vec2> SimplifyLoop(const std::vector<Vec2>& loop, LoopTolerance tolerance) {
  const std::size_t m = loop.size();
  if (tolerance.into_solid_m <= 0.0 || tolerance.into_free_m <= 0.0 || m < 8) return loop;
  std::size_t far = 0;
  for (std::size_t k = 1; k < m; ++k)
    if (Norm(loop[k] - loop[0]) > Norm(loop[far] - loop[0])) far = k;
  std::vector<char> keep(m, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, far}, {far, m}};  // index m is point 0
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a < 2) continue;
    const Segment chord{loop[a % m], loop[b % m]};
    std::size_t worst = a;
    double worst_ratio = -1.0;
    for (std::size_t k = a + 1; k < b; ++k) {
      // A raw point left of the chord (on the free side) means the chord runs through rock.
      const bool chord_in_rock = Cross(chord.b - chord.a, loop[k] - chord.a) >= 0.0;
      const double ratio = PointSegmentDistance(loop[k], chord) /
                           (chord_in_rock ? tolerance.into_solid_m : tolerance.into_free_m);
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = k;
      }
    }
    if (worst_ratio <= 1.0) continue;
    keep[worst] = 1;
    stack.push_back({a, worst});
    stack.push_back({worst, b});
  }
  std::vector<Vec2> out;
  for (std::size_t k = 0; k < m; ++k) {
    if (!keep[k]) continue;
    if (!out.empty() && Norm(loop[k] - out.back()) < 0.01) continue;
    out.push_back(loop[k]);
  }
  while (out.size() > 1 && Norm(out.back() - out.front()) < 0.01) out.pop_back();
  if (out.size() < 4) return loop;
  return out;
}

bool SegmentsTouch(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto within = [](Vec2 p, Vec2 q, Vec2 r) {  // r on segment pq, given the three are collinear
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && within(a, b, c)) || (d2 == 0 && within(a, b, d)) || (d3 == 0 && within(c, d, a)) ||
         (d4 == 0 && within(c, d, b));
}

std::vector<char> CrossingLoops(const std::vector<std::vector<Vec2>>& loops, Vec2 lo, Vec2 hi) {
  constexpr double kBucket_m = 2.0;
  const int buckets = static_cast<int>(std::ceil(std::max(hi.x - lo.x, hi.y - lo.y) / kBucket_m)) + 1;
  struct Edge {
    std::size_t loop, index;
  };
  std::vector<std::vector<Edge>> grid(static_cast<std::size_t>(buckets) * buckets);
  auto bucket_of = [&](double v, double from) {
    return std::clamp(static_cast<int>(std::floor((v - from) / kBucket_m)), 0, buckets - 1);
  };
  for (std::size_t l = 0; l < loops.size(); ++l)
    for (std::size_t k = 0; k < loops[l].size(); ++k) {
      const Vec2 a = loops[l][k], b = loops[l][(k + 1) % loops[l].size()];
      for (int by = bucket_of(std::min(a.y, b.y), lo.y); by <= bucket_of(std::max(a.y, b.y), lo.y); ++by)
        for (int bx = bucket_of(std::min(a.x, b.x), lo.x); bx <= bucket_of(std::max(a.x, b.x), lo.x); ++bx)
          grid[static_cast<std::size_t>(by) * buckets + bx].push_back({l, k});
    }
  std::vector<char> crossing(loops.size(), 0);
  for (const auto& bucket : grid)
    for (std::size_t s = 0; s < bucket.size(); ++s)
      for (std::size_t t = s + 1; t < bucket.size(); ++t) {
        const Edge e = bucket[s], f = bucket[t];
        const std::size_t m = loops[e.loop].size();
        if (e.loop == f.loop && (e.index == f.index || (e.index + 1) % m == f.index || (f.index + 1) % m == e.index))
          continue;  // the same edge or neighbours sharing a vertex
        const auto& le = loops[e.loop];
        const auto& lf = loops[f.loop];
        if (SegmentsTouch(le[e.index], le[(e.index + 1) % m], lf[f.index], lf[(f.index + 1) % lf.size()]))
          crossing[e.loop] = crossing[f.loop] = 1;
      }
  return crossing;
}

// A convex polygon around `center`: n points on a circle of `radius_m` at jittered angles,

std::vector<std::vector<Vec2>> TraceWallLoops(const ContourRaster& raster, Vec2 lo, Vec2 hi) {
  const std::vector<std::vector<Vec2>> raw = TraceContours(raster);
  constexpr std::array<LoopTolerance, 3> kTolerance{{{0.15, 0.03}, {0.05, 0.015}, {0.0, 0.0}}};
  std::vector<int> level(raw.size(), 0);
  std::vector<std::vector<Vec2>> loops(raw.size());
  for (std::size_t l = 0; l < raw.size(); ++l) loops[l] = SimplifyLoop(raw[l], kTolerance[0]);
  for (int round = 0; round < 4; ++round) {
    const std::vector<char> crossing = CrossingLoops(loops, lo, hi);
    bool any = false;
    for (std::size_t l = 0; l < loops.size(); ++l) {
      if (!crossing[l] || level[l] + 1 >= static_cast<int>(kTolerance.size())) continue;
      any = true;
      loops[l] = SimplifyLoop(raw[l], kTolerance[++level[l]]);
    }
    if (!any) break;
  }
  return loops;
}

}  // namespace mldm::sim
