#include "sim/geometry.h"

#include <algorithm>
#include <numbers>

namespace mldm::sim {

double WrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Aabb BoundsOf(const Shape& s) {
  Aabb box;
  if (const auto* c = std::get_if<Circle>(&s)) {
    box.Add(c->center - Vec2{c->radius, c->radius});
    box.Add(c->center + Vec2{c->radius, c->radius});
  } else if (const auto* p = std::get_if<Polygon>(&s)) {
    for (Vec2 v : p->points) box.Add(v);
  } else {
    for (Vec2 v : std::get<Chain>(s).points) box.Add(v);
  }
  return box;
}

bool PointInPolygon(const std::vector<Vec2>& poly, Vec2 p) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

bool PointInShape(const Shape& s, Vec2 p) {
  if (const auto* c = std::get_if<Circle>(&s)) {
    const Vec2 d = p - c->center;
    return Dot(d, d) <= c->radius * c->radius;
  }
  if (const auto* poly = std::get_if<Polygon>(&s)) return PointInPolygon(poly->points, p);
  const auto& chain = std::get<Chain>(s);
  return chain.closed && PointInPolygon(chain.points, p);
}

double PolygonArea(const std::vector<Vec2>& poly) {
  double a = 0.0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) a += Cross(poly[j], poly[i]);
  return 0.5 * a;
}

std::optional<double> RaySegment(Vec2 o, Vec2 d, const Segment& s) {
  const double t = RayEdgeDistance(o, d, s.a, s.b - s.a);
  if (!(t < std::numeric_limits<double>::infinity())) return std::nullopt;
  return t;
}

std::optional<double> RayCircle(Vec2 o, Vec2 d, const Circle& c) {
  const Vec2 m = o - c.center;
  const double b = Dot(m, d);
  const double cc = Dot(m, m) - c.radius * c.radius;
  if (cc > 0.0 && b > 0.0) return std::nullopt;
  const double disc = b * b - cc;
  if (disc < 0.0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  return t < 0.0 ? 0.0 : t;  // origin inside: hit at once
}

double PointSegmentDistance(Vec2 p, const Segment& s) {
  const Vec2 e = s.b - s.a;
  const double len2 = Dot(e, e);
  double t = len2 > 0.0 ? Dot(p - s.a, e) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return Norm(p - (s.a + e * t));
}

std::vector<Vec2> OrientedBox::Corners() const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Vec2 o = pose.position();
  return {o + Rotate({half_length, half_width}, c, s), o + Rotate({-half_length, half_width}, c, s),
          o + Rotate({-half_length, -half_width}, c, s), o + Rotate({half_length, -half_width}, c, s)};
}

namespace {

// Distance from a point, in box coordinates, to the box [-hx, hx] x [-hy, hy].
double PointBoxLocal(Vec2 p, double hx, double hy) {
  const double dx = std::fmax(std::fabs(p.x) - hx, 0.0);
  const double dy = std::fmax(std::fabs(p.y) - hy, 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

Vec2 ToBoxFrame(const OrientedBox& box, Vec2 p) {
  const double c = std::cos(box.pose.theta), s = std::sin(box.pose.theta);
  const Vec2 d = p - box.pose.position();
  return {c * d.x + s * d.y, -s * d.x + c * d.y};
}

}  // namespace

double BoxSegmentDistance(const OrientedBox& box, const Segment& seg) {
  const Vec2 a = ToBoxFrame(box, seg.a), b = ToBoxFrame(box, seg.b);
  const double hx = box.half_length, hy = box.half_width;
  if (SegmentMeetsBox(a, b, {-hx, -hy}, {hx, hy})) return 0.0;
  // Disjoint convex sets: the closest pair has an endpoint of the segment or a box corner.
  double d = std::fmin(PointBoxLocal(a, hx, hy), PointBoxLocal(b, hx, hy));
  const Segment local{a, b};
  for (Vec2 corner : {Vec2{hx, hy}, Vec2{-hx, hy}, Vec2{-hx, -hy}, Vec2{hx, -hy}})
    d = std::fmin(d, PointSegmentDistance(corner, local));
  return d;
}

double BoxCircleDistance(const OrientedBox& box, const Circle& c) {
  return std::fmax(PointBoxLocal(ToBoxFrame(box, c.center), box.half_length, box.half_width) - c.radius, 0.0);
}

double PointAabbDistance(Vec2 p, Vec2 lo, Vec2 hi) {
  const double dx = std::fmax(std::fmax(lo.x - p.x, p.x - hi.x), 0.0);
  const double dy = std::fmax(std::fmax(lo.y - p.y, p.y - hi.y), 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

}  // namespace mldm::sim
