#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numbers>

#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include "sim/input.h"

namespace mldm::sim {

namespace {

b2Vec2 B2(Vec2 p) { return {static_cast<float>(p.x), static_cast<float>(p.y)}; }

bool IsConvexCcwOrCw(const std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double c = Cross(pts[(i + 1) % n] - pts[i], pts[(i + 2) % n] - pts[(i + 1) % n]);
    const int s = c > 1e-9 ? 1 : (c < -1e-9 ? -1 : 0);
    if (s == 0) return false;
    if (sign == 0) sign = s;
    else if (s != sign) return false;
  }
  return true;
}

void AppendEdges(const std::vector<Vec2>& pts, bool closed, std::vector<Segment>& out) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) out.push_back({pts[i], pts[i + 1]});
  if (closed) out.push_back({pts.back(), pts.front()});
}

struct Primitives {
  std::vector<Segment> segments;
  std::vector<Circle> circles;
};

void AddShape(const Shape& s, Primitives& p) {
  if (const auto* c = std::get_if<Circle>(&s)) p.circles.push_back(*c);
  else if (const auto* poly = std::get_if<Polygon>(&s)) AppendEdges(poly->points, true, p.segments);
  else {
    const auto& ch = std::get<Chain>(s);
    AppendEdges(ch.points, ch.closed, p.segments);
  }
}

std::vector<Vec2> BoundsLoop(const ScenarioSpec& s) {
  return {s.bounds_min, {s.bounds_max.x, s.bounds_min.y}, s.bounds_max, {s.bounds_min.x, s.bounds_max.y}};
}

}  // namespace

World::World(ScenarioSpec scenario, SimParams params) : scenario_(std::move(scenario)), params_(params) {
  params_.Validate();
  const Vec2 size = scenario_.bounds_max - scenario_.bounds_min;
  const std::string name = scenario_.name.empty() ? "scenario" : "scenario " + scenario_.name;
  RequireGridCells(size.x, size.y, scenario_.terrain_resolution_m, name, "terrain.resolution_m", "terrain");
  RequireGridCells(size.x, size.y, params_.coverage.resolution_m, name, "sim.coverage.resolution_m", "coverage");
  terrain_ = TerrainField(scenario_);
  coverage_grid_ = GridSpec::Covering(scenario_.bounds_min, scenario_.bounds_max, params_.coverage.resolution_m);

  Primitives sight;
  AppendEdges(BoundsLoop(scenario_), true, sight.segments);
  for (const auto& s : scenario_.walls) AddShape(s, sight);
  for (const auto& s : scenario_.obstacles) AddShape(s, sight);
  Primitives motion = sight;
  Primitives fence_only;
  for (const auto& s : scenario_.fences) {
    AddShape(s, motion);
    AddShape(s, fence_only);
  }
  has_fences_ = !scenario_.fences.empty();
  if (has_fences_)
    fences_ = RayGrid(std::move(fence_only.segments), std::move(fence_only.circles), scenario_.bounds_min, scenario_.bounds_max, 2.0);
  // 2 m cells: few primitives per cell in corridors, few cells per 20 m ray (measured, bench/).
  sight_ = RayGrid(std::move(sight.segments), std::move(sight.circles), scenario_.bounds_min, scenario_.bounds_max, 2.0);
  motion_ = RayGrid(std::move(motion.segments), std::move(motion.circles), scenario_.bounds_min, scenario_.bounds_max, 2.0);

  BuildBox2d();
  for (int i = 0; i < params_.lidar.beams; ++i) {
    const double a = BeamAngle(i, params_.lidar.beams);
    beam_dirs_.push_back({std::cos(a), std::sin(a)});
  }

  const OrientedBox start_box = Footprint(scenario_.start);
  if (FootprintClearance(start_box, 0.05) <= 0.0)
    throw InputError(scenario_.name, "start", "", "the robot's footprint at the start pose touches an obstacle");
  if (terrain_.IsLethal(scenario_.start.position()))
    throw InputError(scenario_.name, "start", "", "the start pose is on lethal terrain");
  BuildFreeSpace();
}

World::~World() = default;

void World::BuildBox2d() {
  b2world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  b2BodyDef def;
  def.type = b2_staticBody;
  b2Body* body = b2world_->CreateBody(&def);
  std::uint32_t segment_cursor = 0;
  std::int32_t circle_cursor = 0;
  auto add_fixture = [&](const b2Shape& shape, FixturePrimitives prims) {
    fixtures_.push_back(prims);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.userData.pointer = fixtures_.size() - 1;
    body->CreateFixture(&fd);
  };
  // The order mirrors the RayGrid construction so segment indices agree with motion_.
  auto add_shape = [&](const Shape& s, bool blocks_sight) {
    FixturePrimitives prims;
    prims.blocks_sight = blocks_sight;
    prims.solid = std::holds_alternative<Polygon>(s);
    if (const auto* c = std::get_if<Circle>(&s)) {
      b2CircleShape shape;
      shape.m_p = B2(c->center);
      shape.m_radius = static_cast<float>(c->radius);
      prims.circle = circle_cursor++;
      add_fixture(shape, prims);
      return;
    }
    const bool closed = std::holds_alternative<Polygon>(s) || std::get<Chain>(s).closed;
    const auto& pts = std::holds_alternative<Polygon>(s) ? std::get<Polygon>(s).points : std::get<Chain>(s).points;
    prims.first_segment = segment_cursor;
    prims.segment_count = static_cast<std::uint32_t>(closed ? pts.size() : pts.size() - 1);
    segment_cursor += prims.segment_count;
    std::vector<b2Vec2> v;
    for (Vec2 p : pts) v.push_back(B2(p));
    if (std::holds_alternative<Polygon>(s) && pts.size() <= b2_maxPolygonVertices && IsConvexCcwOrCw(pts)) {
      b2PolygonShape shape;
      shape.Set(v.data(), static_cast<int32>(v.size()));
      add_fixture(shape, prims);
      return;
    }
    prims.is_chain = true;
    b2ChainShape shape;
    if (closed) {
      shape.CreateLoop(v.data(), static_cast<int32>(v.size()));
    } else {
      const b2Vec2 prev = v[0] + (v[0] - v[1]);
      const b2Vec2 next = v.back() + (v.back() - v[v.size() - 2]);
      shape.CreateChain(v.data(), static_cast<int32>(v.size()), prev, next);
    }
    add_fixture(shape, prims);
  };
  add_shape(Chain{BoundsLoop(scenario_), true}, true);
  for (const auto& s : scenario_.walls) add_shape(s, true);
  for (const auto& s : scenario_.obstacles) add_shape(s, true);
  for (const auto& s : scenario_.fences) add_shape(s, false);
}

template <typename F>
void World::ForEachCandidate(Vec2 lo, Vec2 hi, F&& f) const {
  struct Query {
    const b2BroadPhase* bp;
    const std::vector<FixturePrimitives>* table;
    F* fn;
    bool QueryCallback(int32 proxy_id) {
      const auto* proxy = static_cast<const b2FixtureProxy*>(bp->GetUserData(proxy_id));
      const FixturePrimitives& prims = (*table)[proxy->fixture->GetUserData().pointer];
      (*fn)(prims, proxy->childIndex);
      return true;
    }
  };
  const b2BroadPhase& bp = b2world_->GetContactManager().m_broadPhase;
  Query q{&bp, &fixtures_, &f};
  b2AABB box;
  box.lowerBound = B2(lo);
  box.upperBound = B2(hi);
  bp.Query(&q, box);
}

double World::FootprintClearance(const OrientedBox& box, double cap_m) const {
  Aabb a;
  for (Vec2 c : box.Corners()) a.Add(c);
  const Vec2 pad{cap_m, cap_m};
  double best = cap_m;
  const auto& segs = motion_.segments();
  const auto& circles = motion_.circles();
  // Solid polygons near the footprint; a footprint wholly inside one touches no edge.
  const FixturePrimitives* solids[8];
  int solid_count = 0;
  bool solids_overflow = false;
  // A segment whose bounding box lies farther from the footprint's than the best so far cannot
  // lower it: the distance between the boxes is a lower bound of the true distance. The margin
  // keeps rounding from ever skipping a segment that would have won, so the result is the same
  // as testing every one.
  auto nearer = [&](const Segment& e) {
    const double dx = std::max({0.0, std::min(e.a.x, e.b.x) - a.hi.x, a.lo.x - std::max(e.a.x, e.b.x)});
    const double dy = std::max({0.0, std::min(e.a.y, e.b.y) - a.hi.y, a.lo.y - std::max(e.a.y, e.b.y)});
    const double reach = best + 1e-9;
    if (dx * dx + dy * dy > reach * reach) return;
    best = std::min(best, BoxSegmentDistance(box, e));
  };
  ForEachCandidate(a.lo - pad, a.hi + pad, [&](const FixturePrimitives& p, int32 child) {
    if (best <= 0.0) return;
    if (p.circle >= 0) {
      best = std::min(best, BoxCircleDistance(box, circles[static_cast<std::size_t>(p.circle)]));
      return;
    }
    if (p.is_chain) {
      nearer(segs[p.first_segment + static_cast<std::uint32_t>(child)]);
    } else {
      for (std::uint32_t i = 0; i < p.segment_count; ++i) nearer(segs[p.first_segment + i]);
    }
    if (p.solid && std::find(solids, solids + solid_count, &p) == solids + solid_count) {
      if (solid_count < 8) solids[solid_count++] = &p;
      else solids_overflow = true;
    }
  });
  if (best > 0.0) {
    // Even-odd test over the polygon's own edges (no copy: this runs every tick).
    auto inside = [&](const FixturePrimitives& p) {
      const Vec2 q = box.pose.position();
      bool in = false;
      for (std::uint32_t i = 0; i < p.segment_count; ++i) {
        const Segment& e = segs[p.first_segment + i];
        if ((e.a.y > q.y) != (e.b.y > q.y) && q.x < e.a.x + (q.y - e.a.y) * (e.b.x - e.a.x) / (e.b.y - e.a.y)) in = !in;
      }
      return in;
    };
    for (int i = 0; i < solid_count && best > 0.0; ++i)
      if (inside(*solids[i])) best = 0.0;
    if (solids_overflow && best > 0.0)
      for (const auto& p : fixtures_)
        if (p.solid && inside(p)) best = 0.0;
  }
  return std::max(best, 0.0);
}

double World::PointClearance(Vec2 p, double cap_m) const {
  double best = cap_m;
  const auto& segs = motion_.segments();
  const auto& circles = motion_.circles();
  ForEachCandidate(p - Vec2{cap_m, cap_m}, p + Vec2{cap_m, cap_m}, [&](const FixturePrimitives& prims, int32 child) {
    if (prims.circle >= 0) {
      const Circle& c = circles[static_cast<std::size_t>(prims.circle)];
      best = std::min(best, std::max(0.0, Norm(p - c.center) - c.radius));
    } else if (prims.is_chain) {
      best = std::min(best, PointSegmentDistance(p, segs[prims.first_segment + static_cast<std::uint32_t>(child)]));
    } else {
      for (std::uint32_t i = 0; i < prims.segment_count; ++i)
        best = std::min(best, PointSegmentDistance(p, segs[prims.first_segment + i]));
    }
  });
  return best;
}

double World::BeamAngle(int i, int n) { return -std::numbers::pi + (2.0 * std::numbers::pi * i) / n; }

const std::vector<Vec2>& World::BeamUnitVectors(int n) {
  // One table per beam count (map nodes stay put, so references handed out stay valid).
  thread_local std::map<int, std::vector<Vec2>> tables;
  auto [it, fresh] = tables.try_emplace(n);
  if (fresh)
    for (int i = 0; i < n; ++i) {
      const double a = BeamAngle(i, n);
      it->second.push_back({std::cos(a), std::sin(a)});
    }
  return it->second;
}

double World::CastRay(Vec2 origin, double angle, double max_range) const {
  return sight_.Cast(origin, {std::cos(angle), std::sin(angle)}, max_range);
}

void World::Scan(const Pose2& pose, double max_range, std::span<float> ranges) const {
  const int n = static_cast<int>(ranges.size());
  const Vec2 o = pose.position();
  if (static_cast<std::size_t>(n) == beam_dirs_.size()) {
    // Rotate the precomputed beam directions instead of two trigonometric calls per beam.
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    for (int i = 0; i < n; ++i)
      ranges[static_cast<std::size_t>(i)] =
          static_cast<float>(sight_.Cast(o, Rotate(beam_dirs_[static_cast<std::size_t>(i)], c, s), max_range));
    return;
  }
  for (int i = 0; i < n; ++i) {
    const double a = pose.theta + BeamAngle(i, n);
    ranges[static_cast<std::size_t>(i)] = static_cast<float>(sight_.Cast(o, {std::cos(a), std::sin(a)}, max_range));
  }
}

double World::CastRayBox2d(Vec2 origin, double angle, double max_range, bool include_fences) const {
  // Brute force over every fixture and child with Box2D's shape ray casts. Chain children are
  // one-sided in Box2D 2.4; our walls are solid from both sides, so test them as two-sided edges.
  b2RayCastInput in;
  in.p1 = B2(origin);
  in.p2 = B2(origin + Vec2{std::cos(angle), std::sin(angle)} * max_range);
  in.maxFraction = 1.0f;
  b2Transform identity;
  identity.SetIdentity();
  float best = 1.0f;
  for (b2Fixture* f = b2world_->GetBodyList()->GetFixtureList(); f; f = f->GetNext()) {
    if (!include_fences && !fixtures_[f->GetUserData().pointer].blocks_sight) continue;
    const b2Shape* shape = f->GetShape();
    for (int32 child = 0; child < shape->GetChildCount(); ++child) {
      b2RayCastOutput out;
      bool hit;
      if (shape->GetType() == b2Shape::e_chain) {
        b2EdgeShape edge;
        static_cast<const b2ChainShape*>(shape)->GetChildEdge(&edge, child);
        edge.m_oneSided = false;
        hit = edge.RayCast(&out, in, identity, 0);
      } else {
        hit = shape->RayCast(&out, in, identity, child);
      }
      if (hit) best = std::min(best, out.fraction);
    }
  }
  return static_cast<double>(best) * max_range;
}

double World::FootprintClearanceBox2d(const OrientedBox& box, double cap_m) const {
  b2PolygonShape robot;
  robot.SetAsBox(static_cast<float>(box.half_length), static_cast<float>(box.half_width));
  b2Transform xf_robot(B2(box.pose.position()), b2Rot(static_cast<float>(box.pose.theta)));
  b2Transform identity;
  identity.SetIdentity();
  double best = cap_m;
  for (b2Fixture* f = b2world_->GetBodyList()->GetFixtureList(); f; f = f->GetNext()) {
    const b2Shape* shape = f->GetShape();
    for (int32 child = 0; child < shape->GetChildCount(); ++child) {
      b2DistanceInput in;
      in.proxyA.Set(&robot, 0);
      in.proxyB.Set(shape, child);
      in.transformA = xf_robot;
      in.transformB = identity;
      in.useRadii = false;
      b2SimplexCache cache;
      cache.count = 0;
      b2DistanceOutput out;
      b2Distance(&out, &cache, &in);
      double d = out.distance;
      if (shape->GetType() == b2Shape::e_circle) d = std::max(0.0, d - shape->m_radius);
      best = std::min(best, d);
    }
  }
  return best;
}

namespace {

// Cells whose centres are reachable from `from` through `grid`'s geometry, neighbour centre to
// neighbour centre (4-connected).
std::vector<std::uint8_t> FloodFill(const GridSpec& g, const RayGrid& geometry, Vec2 from) {
  std::vector<std::uint8_t> cells(g.size(), 0);
  const int sx = g.CellX(from.x), sy = g.CellY(from.y);
  if (!g.Contains(sx, sy) || geometry.Blocked(from, g.Center(sx, sy))) return cells;
  std::deque<std::pair<int, int>> queue;
  cells[g.Index(sx, sy)] = 1;
  queue.emplace_back(sx, sy);
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    const Vec2 c = g.Center(x, y);
    constexpr int kDx[4] = {1, -1, 0, 0}, kDy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + kDx[k], ny = y + kDy[k];
      if (!g.Contains(nx, ny)) continue;
      std::uint8_t& cell = cells[g.Index(nx, ny)];
      if (cell || geometry.Blocked(c, g.Center(nx, ny))) continue;
      cell = 1;
      queue.emplace_back(nx, ny);
    }
  }
  return cells;
}

}  // namespace

void World::BuildFreeSpace() {
  free_cells_ = FloodFill(coverage_grid_, motion_, scenario_.start.position());
  free_cell_count_ = static_cast<std::size_t>(std::count(free_cells_.begin(), free_cells_.end(), 1));
  seen_cells_ = scenario_.fences.empty() ? free_cells_ : FloodFill(coverage_grid_, sight_, scenario_.start.position());
}

}  // namespace mldm::sim
