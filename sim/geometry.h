/// @file
/// Plane geometry used everywhere in the simulator: vectors, poses, the scenario's shapes and
/// the closed-form distance and intersection routines behind LiDAR, contact and clearance.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

namespace mldm::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  bool operator==(const Vec2&) const = default;
};

inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Vec2 a) { return std::sqrt(Dot(a, a)); }
inline Vec2 Rotate(Vec2 a, double c, double s) { return {c * a.x - s * a.y, s * a.x + c * a.y}; }

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;  ///< rad, counter-clockwise from +x
  Vec2 position() const { return {x, y}; }
  bool operator==(const Pose2&) const = default;
};

/// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

/// Shapes a scenario is written in. A polygon is simple (convex or not); a chain is a
/// polyline, closed when `closed` is set.
struct Polygon {
  std::vector<Vec2> points;
};
struct Circle {
  Vec2 center;
  double radius = 0.0;
};
struct Chain {
  std::vector<Vec2> points;
  bool closed = false;
};
using Shape = std::variant<Polygon, Circle, Chain>;

struct Aabb {
  Vec2 lo{+INFINITY, +INFINITY};
  Vec2 hi{-INFINITY, -INFINITY};
  void Add(Vec2 p) {
    lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y)};
    hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y)};
  }
};
Aabb BoundsOf(const Shape& s);

/// True when p lies inside the polygon (even-odd rule).
bool PointInPolygon(const std::vector<Vec2>& poly, Vec2 p);
bool PointInShape(const Shape& s, Vec2 p);  ///< chains: closed ones by even-odd, open never
double PolygonArea(const std::vector<Vec2>& poly);  ///< signed, CCW positive

/// The primitives that geometry is reduced to for queries: segments and circles.
struct Segment {
  Vec2 a;
  Vec2 b;
};

/// Ray parameter t >= 0 of the first hit of o + t d (|d| = 1) with the primitive, if any.
/// The distance along unit direction d from o to segment a..a + e, +infinity when the ray
/// misses it (inline: the LiDAR's cell loop calls it with each segment's e formed once).
inline double RayEdgeDistance(Vec2 o, Vec2 d, Vec2 a, Vec2 e) {
  constexpr double kMiss = std::numeric_limits<double>::infinity();
  const double denom = Cross(d, e);
  if (denom == 0.0) return kMiss;  // parallel: a grazing ray sees no wall
  const Vec2 ao = a - o;
  // The position along the segment first: most segments a ray is tested against pass beside it,
  // and the second division is then not needed.
  const double u = Cross(ao, d) / denom;
  if (u < 0.0 || u > 1.0) return kMiss;
  const double t = Cross(ao, e) / denom;
  return t >= 0.0 ? t : kMiss;
}
std::optional<double> RaySegment(Vec2 o, Vec2 d, const Segment& s);
std::optional<double> RayCircle(Vec2 o, Vec2 d, const Circle& c);

double PointSegmentDistance(Vec2 p, const Segment& s);

/// An oriented rectangle (the robot footprint): centre pose, half length along the heading,
/// half width across it.
struct OrientedBox {
  Pose2 pose;
  double half_length = 0.5;
  double half_width = 0.35;
  /// Corners in world coordinates, counter-clockwise from front-left.
  std::vector<Vec2> Corners() const;
};

/// Euclidean distance between the box and the primitive; 0 when they touch or overlap.
double BoxSegmentDistance(const OrientedBox& box, const Segment& s);
double BoxCircleDistance(const OrientedBox& box, const Circle& c);
/// Whether the segment a->b meets the axis-aligned box [lo, hi] (touching counts); a segment
/// with a NaN coordinate meets no box. The one segment-box clipping: the LiDAR grid's cells
/// and the footprint's contact test both use it.
inline bool SegmentMeetsBox(Vec2 a, Vec2 b, Vec2 lo, Vec2 hi) {
  // Liang-Barsky: the part of a + t (b - a), t in [0, 1], inside each of the four half planes.
  // The maxima and minima keep a NaN ratio (a NaN coordinate), so that the last test fails.
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - lo.x, hi.x - a.x, a.y - lo.y, hi.y - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;  // parallel to this side and outside it
    } else {
      const double r = q[i] / p[i];
      if (p[i] < 0.0) t0 = r <= t0 ? t0 : r;
      else t1 = r >= t1 ? t1 : r;
      if (t0 > t1) return false;
    }
  }
  return t0 <= t1;
}

/// Distance from a point to an axis-aligned square [lo, hi].
double PointAabbDistance(Vec2 p, Vec2 lo, Vec2 hi);

}  // namespace mldm::sim
