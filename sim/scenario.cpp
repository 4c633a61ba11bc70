#include "sim/scenario.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim/contours.h"
#include "sim/input.h"
#include "sim/occupancy.h"
#include "sim/terrain.h"

namespace mldm::sim {

namespace {

constexpr double kMaxExtent_m = 5000.0;

std::size_t ShapeVertexCount(const Shape& s) {
  if (const auto* p = std::get_if<Polygon>(&s)) return p->points.size();
  if (const auto* c = std::get_if<Chain>(&s)) return c->points.size();
  return 1;  // a circle
}

Vec2 ReadPoint(const JsonNode& n) {
  if (n.Size() != 2) n.Fail("expected a point [x, y]");
  const Vec2 p{n.Index(0).Number(), n.Index(1).Number()};
  if (std::fabs(p.x) > kMaxExtent_m || std::fabs(p.y) > kMaxExtent_m) n.Fail("coordinate out of range");
  return p;
}

std::vector<Vec2> ReadPoints(const JsonNode& n, std::size_t min_count) {
  const std::size_t count = n.Size();
  if (count < min_count) n.Fail("needs at least " + std::to_string(min_count) + " points");
  std::vector<Vec2> pts;
  pts.reserve(count);
  for (std::size_t i = 0; i < count; ++i) pts.push_back(ReadPoint(n.Index(i)));
  for (std::size_t i = 1; i < count; ++i)
    if (Norm(pts[i] - pts[i - 1]) < 0.01) n.Index(i).Fail("lies within 1 cm of the previous point");
  return pts;
}

// Reads a shape from an object that has exactly one of polygon, box, circle or chain.
// `extra` lists the other keys the caller allows (terrain features).
Shape ReadShape(const JsonNode& n, std::initializer_list<std::string_view> extra = {}) {
  n.RequireObject();
  int kinds = 0;
  for (const char* k : {"polygon", "box", "circle", "chain"}) kinds += n.Has(k) ? 1 : 0;
  if (kinds != 1) n.Fail("a shape needs exactly one of polygon, box, circle, chain");
  for (auto it = n.json().begin(); it != n.json().end(); ++it) {
    const std::string& key = it.key();
    bool ok = key == "polygon" || key == "box" || key == "circle" || key == "chain" || key == "closed";
    for (auto e : extra) ok = ok || key == e;
    if (!ok) n.At(key).Fail("unknown field");
  }
  if (n.Has("polygon")) {
    const JsonNode p = n.At("polygon");
    Polygon poly{ReadPoints(p, 3)};
    if (std::fabs(PolygonArea(poly.points)) < 1e-6) p.Fail("polygon has no area");
    // Thinner than 1 cm across its longest side, a polygon collapses in the physics engine's
    // single precision (found by fuzzing: Box2D's hull then asserts).
    double longest = 0.0;
    for (std::size_t i = 0; i < poly.points.size(); ++i)
      longest = std::max(longest, Norm(poly.points[(i + 1) % poly.points.size()] - poly.points[i]));
    if (2.0 * std::fabs(PolygonArea(poly.points)) / longest < 0.01) p.Fail("polygon thinner than 1 cm");
    return poly;
  }
  if (n.Has("box")) {
    const JsonNode b = n.At("box");
    b.AllowOnly({"min", "max"});
    const Vec2 lo = ReadPoint(b.At("min")), hi = ReadPoint(b.At("max"));
    if (!(hi.x > lo.x && hi.y > lo.y)) b.At("max").Fail("box max must exceed min in x and y");
    if (hi.x - lo.x < 0.01 || hi.y - lo.y < 0.01) b.At("max").Fail("box thinner than 1 cm");
    return Polygon{{lo, {hi.x, lo.y}, hi, {lo.x, hi.y}}};
  }
  if (n.Has("circle")) {
    const JsonNode c = n.At("circle");
    c.AllowOnly({"center", "radius"});
    return Circle{ReadPoint(c.At("center")), c.At("radius").Positive()};
  }
  Chain chain{ReadPoints(n.At("chain"), 2), n.Has("closed") ? n.At("closed").Bool() : false};
  if (chain.closed && chain.points.size() < 3) n.At("chain").Fail("a closed chain needs at least 3 points");
  return chain;
}

std::vector<Shape> ReadShapes(const JsonNode& doc, std::string_view key) {
  std::vector<Shape> out;
  if (!doc.Has(key)) return out;
  const JsonNode list = doc.At(key);
  for (std::size_t i = 0; i < list.Size(); ++i) out.push_back(ReadShape(list.Index(i)));
  return out;
}

TerrainFeatures ReadFeatures(const JsonNode& n, const TerrainFeatures& base) {
  TerrainFeatures f = base;
  if (n.Has("slope_rad")) f.slope_rad = n.At("slope_rad").InRange(0.0, 1.5);
  if (n.Has("step_m")) f.step_m = n.At("step_m").InRange(0.0, 100.0);
  if (n.Has("roughness_m")) f.roughness_m = n.At("roughness_m").InRange(0.0, 10.0);
  return f;
}

nlohmann::json PointJson(Vec2 p) { return nlohmann::json::array({p.x, p.y}); }

nlohmann::json PointsJson(const std::vector<Vec2>& pts) {
  auto a = nlohmann::json::array();
  for (Vec2 p : pts) a.push_back(PointJson(p));
  return a;
}

nlohmann::json ShapeJson(const Shape& s) {
  if (const auto* c = std::get_if<Circle>(&s))
    return {{"circle", {{"center", PointJson(c->center)}, {"radius", c->radius}}}};
  if (const auto* p = std::get_if<Polygon>(&s)) return {{"polygon", PointsJson(p->points)}};
  const auto& ch = std::get<Chain>(s);
  return {{"chain", PointsJson(ch.points)}, {"closed", ch.closed}};
}

nlohmann::json ShapesJson(const std::vector<Shape>& shapes) {
  auto a = nlohmann::json::array();
  for (const auto& s : shapes) a.push_back(ShapeJson(s));
  return a;
}

nlohmann::json FeaturesJson(const TerrainFeatures& f) {
  return {{"slope_rad", f.slope_rad}, {"step_m", f.step_m}, {"roughness_m", f.roughness_m}};
}

// A map named by a scenario ({"yaml": PATH, "fingerprint": HEX}): loaded from PATH (relative to
// base_dir), checked against the fingerprint when one is given, and named in `source_ref` by
// its absolute path and fingerprint.
std::shared_ptr<const OccupancyGrid> LoadMapRef(const JsonNode& ref, const std::string& base_dir, nlohmann::json& source_ref) {
  namespace fs = std::filesystem;
  fs::path path(ref.At("yaml").String());
  if (path.is_relative() && !base_dir.empty()) path = fs::path(base_dir) / path;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  auto grid = std::make_shared<const OccupancyGrid>(LoadOccupancyGrid(ec ? path.string() : absolute.string()));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, grid->fingerprint);
  if (ref.Has("fingerprint") && ref.At("fingerprint").String() != hex)
    ref.At("fingerprint").Fail(std::string("the map has changed since this was recorded (its fingerprint is now ") + hex + ")");
  source_ref = {{"yaml", ec ? path.string() : absolute.string()}, {"fingerprint", hex}};
  return grid;
}

bool Drivable(std::int8_t v) { return v >= 0 && v < 100; }

// The world of an occupancy grid (docs/SIMULATOR.md): occupied and unknown cells are solid
// (they block motion and sight); the boundary of the drivable cells, traced at the cell edges
// and simplified as the cave's is, becomes closed wall chains; the bounds hold the grid and one
// cell more. Without a start: the cell farthest from any solid cell in the largest 4-connected
// drivable region (the lowest cell index of the ties), facing along the map's x axis.
void BuildOccupancyWorld(const OccupancyGrid& g, const JsonNode& where, const JsonNode* start_node, ScenarioSpec& spec,
                         std::int64_t max_regions = MapLimits{}.max_regions) {
  const bool has_start = start_node != nullptr;
  const int w = g.width, h = g.height;
  const double res = g.resolution_m;
  ContourRaster raster;
  raster.nx = w + 2;
  raster.ny = h + 2;
  raster.cell_m = res;
  raster.origin = {-res, -res};
  raster.value.assign(static_cast<std::size_t>(raster.nx) * raster.ny, -0.5);
  std::size_t drivable = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      if (Drivable(g.At(i, j))) {
        raster.value[raster.Index(i + 1, j + 1)] = 0.5;
        ++drivable;
      }
  if (drivable == 0) where.Fail("the map has no free cell");
  // 4-connected regions of drivable cells, by label.
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1);
  std::vector<std::size_t> region_size;
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < label.size(); ++start) {
    if (label[start] >= 0 || !Drivable(g.value[start])) continue;
    const int id = static_cast<int>(region_size.size());
    std::size_t count = 0;
    label[start] = id;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      ++count;
      const int i = static_cast<int>(k % w), j = static_cast<int>(k / w);
      const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
      for (int n = 0; n < 4; ++n) {
        if (ni[n] < 0 || nj[n] < 0 || ni[n] >= w || nj[n] >= h) continue;
        const std::size_t other = static_cast<std::size_t>(nj[n]) * w + ni[n];
        if (label[other] >= 0 || !Drivable(g.value[other])) continue;
        label[other] = id;
        stack.push_back(other);
      }
    }
    region_size.push_back(count);
  }
  // Solid islands (8-connected, the grid's outside counted as one): with the free regions, the
  // wall loops the map traces into. A speckled map (isolated pixels) would make millions.
  {
    std::size_t islands = 0;
    std::vector<std::uint8_t> seen(raster.value.size(), 0);
    const int nx = raster.nx, ny = raster.ny;
    for (std::size_t start = 0; start < seen.size() && region_size.size() + islands <= static_cast<std::size_t>(max_regions); ++start) {
      if (seen[start] || raster.value[start] > 0.0) continue;
      ++islands;
      seen[start] = 1;
      stack.assign(1, start);
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        const int i = static_cast<int>(k % nx), j = static_cast<int>(k / nx);
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj;
            if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
            const std::size_t o = static_cast<std::size_t>(b) * nx + a;
            if (seen[o] || raster.value[o] > 0.0) continue;
            seen[o] = 1;
            stack.push_back(o);
          }
      }
    }
    if (region_size.size() + islands > static_cast<std::size_t>(max_regions))
      where.Fail("the map has more than " + std::to_string(max_regions) +
                 " separate free regions and solid islands (each a wall loop): a speckled map? clean it up first");
  }
  const double c = std::cos(g.origin.theta), s = std::sin(g.origin.theta);
  auto to_world = [&](Vec2 p) { return Vec2{g.origin.x + c * p.x - s * p.y, g.origin.y + s * p.x + c * p.y}; };
  for (auto& loop : TraceWallLoops(raster, {-res, -res}, {(w + 1) * res, (h + 1) * res})) {
    for (Vec2& p : loop) p = to_world(p);
    spec.walls.push_back(Chain{std::move(loop), true});
  }
  Vec2 lo, hi;
  g.Bounds(lo, hi);
  spec.bounds_min = lo - Vec2{res, res};
  spec.bounds_max = hi + Vec2{res, res};

  int region = -1;
  if (has_start) {
    int i = 0, j = 0;
    if (!g.CellAt(spec.start.position(), i, j)) start_node->Fail("start lies outside the map");
    const std::size_t k = static_cast<std::size_t>(j) * w + i;
    if (!Drivable(g.value[k]))
      start_node->Fail("start lies on an " + std::string(g.value[k] < 0 ? "unknown" : "occupied") + " cell of the map (" + std::to_string(i) + ", " +
                 std::to_string(j) + ")");
    region = label[k];
  } else {
    region = static_cast<int>(std::max_element(region_size.begin(), region_size.end()) - region_size.begin());
    std::vector<std::uint8_t> solid(raster.value.size());
    for (std::size_t k = 0; k < solid.size(); ++k) solid[k] = raster.value[k] < 0.0 ? 1 : 0;
    const std::vector<float> dist = DistanceTransform(solid, raster.nx, raster.ny);
    std::size_t best = 0;
    float best_d = -1.0f;
    for (std::size_t k = 0; k < label.size(); ++k) {
      if (label[k] != region) continue;
      const int i = static_cast<int>(k % w), j = static_cast<int>(k / w);
      const float d = dist[raster.Index(i + 1, j + 1)];
      if (d > best_d) {
        best_d = d;
        best = k;
      }
    }
    // From the cell's centre to the nearest solid cell's edge.
    const double clearance_m = (best_d - 0.5) * res;
    if (clearance_m < 0.5)
      where.Fail("no free cell of the map is 0.5 m clear of obstacles and unknown space (the clearest is " + std::to_string(clearance_m) +
                 " m): give a start");
    const Vec2 p = g.CellCenter(static_cast<int>(best % w), static_cast<int>(best / w));
    spec.start = {p.x, p.y, WrapAngle(g.origin.theta)};
  }
  spec.stated_free_area_m2 = static_cast<double>(region_size[static_cast<std::size_t>(region)]) * res * res;
}

TerrainMask ReadMask(const JsonNode& m, const std::string& base_dir, nlohmann::json& source_ref) {
  m.RequireObject();
  m.AllowOnly({"yaml", "fingerprint", "feature", "from", "to", "lethal_min"});
  TerrainMask mask;
  nlohmann::json ref;
  mask.grid = LoadMapRef(m, base_dir, ref);
  mask.feature = m.At("feature").String();
  source_ref = ref;
  source_ref["feature"] = mask.feature;

  if (mask.feature == "lethal") {
    for (const char* k : {"from", "to"})
      if (m.Has(k)) m.At(k).Fail("not used by a lethal mask (lethal_min is)");
    if (m.Has("lethal_min")) mask.lethal_min = static_cast<int>(m.At("lethal_min").Integer(1, 100));
    source_ref["lethal_min"] = mask.lethal_min;
    mask.source = source_ref;
    return mask;
  }
  double hi = 0.0;
  if (mask.feature == "slope_rad") hi = 1.5;
  else if (mask.feature == "step_m") hi = 100.0;
  else if (mask.feature == "roughness_m") hi = 10.0;
  else m.At("feature").Fail("expected lethal, slope_rad, step_m or roughness_m");
  if (m.Has("lethal_min")) m.At("lethal_min").Fail("used only by a lethal mask");
  mask.from = m.Has("from") ? m.At("from").InRange(0.0, hi) : 0.0;
  mask.to = m.At("to").InRange(0.0, hi);
  source_ref["from"] = mask.from;
  source_ref["to"] = mask.to;
  mask.source = source_ref;
  return mask;
}

}  // namespace

ScenarioSpec ParseScenario(const nlohmann::json& json_doc, const std::string& file, const std::string& base_dir) {
  const JsonNode doc(json_doc, file);
  doc.RequireObject();
  doc.AllowOnly({"format", "name", "bounds", "start", "walls", "obstacles", "fences", "terrain", "generator", "occupancy"});
  const JsonNode format = doc.At("format");
  if (format.String() != kScenarioFormat) format.Fail(std::string("expected \"") + kScenarioFormat + "\"");

  ScenarioSpec spec;
  nlohmann::json source = json_doc;
  auto read_start = [&] {
    const JsonNode s = doc.At("start");
    s.AllowOnly({"x", "y", "theta"});
    spec.start = {s.At("x").Number(), s.At("y").Number(), s.Has("theta") ? s.At("theta").Number() : 0.0};
  };
  if (doc.Has("generator") && doc.Has("occupancy")) doc.At("occupancy").Fail("not allowed with a generator");
  if (doc.Has("occupancy")) {
    for (const char* k : {"bounds", "walls"})
      if (doc.Has(k)) doc.At(k).Fail("not allowed with an occupancy map (the map makes it)");
    const JsonNode o = doc.At("occupancy");
    o.RequireObject();
    o.AllowOnly({"yaml", "fingerprint"});
    const auto grid = LoadMapRef(o, base_dir, source["occupancy"]);
    const bool has_start = doc.Has("start");
    if (has_start) read_start();
    if (has_start) {
      const JsonNode start_node = doc.At("start");
      BuildOccupancyWorld(*grid, o, &start_node, spec);
    } else {
      BuildOccupancyWorld(*grid, o, nullptr, spec);
    }
    spec.name = std::filesystem::path(o.At("yaml").String()).stem().string();
    // Scale and raw maps' cells between free and occupied are drivable, and as rough as they
    // are occupied: roughness 0.2 m (the risk model's default critical roughness) at 100.
    if (std::any_of(grid->value.begin(), grid->value.end(), [](std::int8_t v) { return v > 0 && v < 100; })) {
      nlohmann::json ref = source["occupancy"];
      ref.update({{"feature", "roughness_m"}, {"from", 0.0}, {"to", 0.2}});
      spec.terrain_masks.push_back({grid, "roughness_m", 0.0, 0.2, 100, ref});
    }
  } else if (doc.Has("generator")) {
    const JsonNode g = doc.At("generator");
    g.AllowOnly({"family", "seed", "params"});
    GeneratorSpec gen;
    gen.family = g.At("family").String();
    if (g.Has("seed")) gen.seed = g.At("seed").Seed();
    if (g.Has("params")) {
      g.At("params").RequireObject();
      gen.params = g.At("params").json();
    }
    for (const char* k : {"bounds", "start", "walls"})
      if (doc.Has(k)) doc.At(k).Fail("not allowed with a generator (the generator makes it)");
    if (gen.family == "subway") spec = GenerateSubway(gen, file);
    else if (gen.family == "maze") spec = GenerateMaze(gen, file);
    else if (gen.family == "cave") spec = GenerateCave(gen, file);
    else g.At("family").Fail("unknown generator (expected subway, maze or cave)");
    spec.generator = gen;
    if (spec.name.empty()) spec.name = gen.family;
  } else {
    const JsonNode b = doc.At("bounds");
    b.AllowOnly({"min", "max"});
    spec.bounds_min = ReadPoint(b.At("min"));
    spec.bounds_max = ReadPoint(b.At("max"));
    if (!(spec.bounds_max.x > spec.bounds_min.x && spec.bounds_max.y > spec.bounds_min.y))
      b.At("max").Fail("bounds max must exceed min in x and y");
    read_start();
    const JsonNode s = doc.At("start");
    if (spec.start.x <= spec.bounds_min.x || spec.start.x >= spec.bounds_max.x ||
        spec.start.y <= spec.bounds_min.y || spec.start.y >= spec.bounds_max.y)
      s.Fail("start must lie inside the bounds");
    spec.walls = ReadShapes(doc, "walls");
  }
  if (doc.Has("name")) spec.name = doc.At("name").String();
  for (auto& s : ReadShapes(doc, "obstacles")) spec.obstacles.push_back(std::move(s));
  for (auto& s : ReadShapes(doc, "fences")) spec.fences.push_back(std::move(s));
  if (doc.Has("terrain")) {
    const JsonNode t = doc.At("terrain");
    t.AllowOnly({"resolution_m", "default", "masks", "regions"});
    if (t.Has("resolution_m")) spec.terrain_resolution_m = t.At("resolution_m").InRange(0.05, 5.0);
    if (t.Has("default")) {
      t.At("default").AllowOnly({"slope_rad", "step_m", "roughness_m"});
      spec.terrain_default = ReadFeatures(t.At("default"), {});
    }
    if (t.Has("masks")) {
      const JsonNode masks = t.At("masks");
      nlohmann::json& refs = source["terrain"]["masks"];
      for (std::size_t i = 0; i < masks.Size(); ++i) spec.terrain_masks.push_back(ReadMask(masks.Index(i), base_dir, refs[i]));
    }
    if (t.Has("regions")) {
      const JsonNode regions = t.At("regions");
      for (std::size_t i = 0; i < regions.Size(); ++i) {
        const JsonNode r = regions.Index(i);
        TerrainRegion region;
        region.shape = ReadShape(r, {"slope_rad", "step_m", "roughness_m", "lethal"});
        region.features = ReadFeatures(r, {});
        region.lethal = r.Has("lethal") ? r.At("lethal").Bool() : false;
        spec.terrain.push_back(std::move(region));
      }
    }
  }
  const Vec2 size = spec.bounds_max - spec.bounds_min;
  if (size.x > kMaxExtent_m || size.y > kMaxExtent_m) (doc.Has("bounds") ? doc.At("bounds") : doc).Fail("world larger than 5 km");
  RequireGridCells(size.x, size.y, spec.terrain_resolution_m, file, "terrain.resolution_m", "terrain");
  // Geometry: a bounded number of shapes and vertices (each is a Box2D fixture and ray-cast edge).
  std::size_t shapes = spec.terrain.size(), vertices = 0;
  for (const auto* list : {&spec.walls, &spec.obstacles, &spec.fences}) {
    shapes += list->size();
    for (const Shape& s : *list) vertices += ShapeVertexCount(s);
  }
  for (const TerrainRegion& r : spec.terrain) vertices += ShapeVertexCount(r.shape);
  if (shapes > kMaxScenarioShapes)
    throw InputError(file, "walls", std::to_string(shapes) + " shapes", "more than the limit of " + std::to_string(kMaxScenarioShapes));
  if (vertices > kMaxScenarioVertices)
    throw InputError(file, "walls", std::to_string(vertices) + " vertices",
                     "more than the limit of " + std::to_string(kMaxScenarioVertices));
  spec.source = std::move(source);
  return spec;
}

nlohmann::json ScenarioToJson(const ScenarioSpec& spec) {
  nlohmann::json masks = nlohmann::json::array();
  for (const auto& m : spec.terrain_masks) masks.push_back(m.source);
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& r : spec.terrain) {
    nlohmann::json j = ShapeJson(r.shape);
    j.update(FeaturesJson(r.features));
    if (r.lethal) j["lethal"] = true;
    regions.push_back(std::move(j));
  }
  return {{"format", kScenarioFormat},
          {"name", spec.name},
          {"bounds", {{"min", PointJson(spec.bounds_min)}, {"max", PointJson(spec.bounds_max)}}},
          {"start", {{"x", spec.start.x}, {"y", spec.start.y}, {"theta", spec.start.theta}}},
          {"walls", ShapesJson(spec.walls)},
          {"obstacles", ShapesJson(spec.obstacles)},
          {"fences", ShapesJson(spec.fences)},
          {"terrain",
           {{"resolution_m", spec.terrain_resolution_m},
            {"default", FeaturesJson(spec.terrain_default)},
            {"masks", masks},
            {"regions", regions}}}};
}

ScenarioSpec ScenarioFromSource(const nlohmann::json& source, const std::string& origin) {
  return ParseScenario(source, origin);
}

ScenarioSpec LoadScenario(const std::string& name_or_path) {
  RequireUtf8(name_or_path, "--scenario", "");
  std::string family = name_or_path;
  std::string seed_text;
  if (const auto colon = name_or_path.find(':'); colon != std::string::npos) {
    family = name_or_path.substr(0, colon);
    seed_text = name_or_path.substr(colon + 1);
  }
  if (family == "subway" || family == "maze" || family == "cave") {
    nlohmann::json gen = {{"family", family}};
    if (!seed_text.empty()) {
      std::uint64_t seed = 0;
      std::size_t used = 0;
      try {
        seed = std::stoull(seed_text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != seed_text.size() || seed_text[0] == '-')
        throw InputError("--scenario " + name_or_path, "", "", "expected a non-negative integer seed after ':'");
      gen["seed"] = seed;
    }
    return ParseScenario({{"format", kScenarioFormat}, {"generator", gen}}, "--scenario " + name_or_path);
  }
  const std::filesystem::path path(name_or_path);
  std::string ext = path.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".pgm" || ext == ".png")
    throw InputError(name_or_path, "", "", "an image alone is not a map: give the map_server YAML that names it (resolution, origin, ...)");
  if (ext == ".yaml" || ext == ".yml")
    return ParseScenario({{"format", kScenarioFormat}, {"occupancy", {{"yaml", name_or_path}}}}, "--scenario " + name_or_path);
  return ParseScenario(ReadJsonFile(name_or_path), name_or_path, path.parent_path().string());
}

}  // namespace mldm::sim
