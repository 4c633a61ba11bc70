#include "sim/scenario.h"

#include <cmath>
#include <filesystem>

#include "sim/input.h"

namespace mldm::sim {

namespace {

constexpr double kMaxExtent_m = 5000.0;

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
    return poly;
  }
  if (n.Has("box")) {
    const JsonNode b = n.At("box");
    b.AllowOnly({"min", "max"});
    const Vec2 lo = ReadPoint(b.At("min")), hi = ReadPoint(b.At("max"));
    if (!(hi.x > lo.x && hi.y > lo.y)) b.At("max").Fail("box max must exceed min in x and y");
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

}  // namespace

ScenarioSpec ParseScenario(const nlohmann::json& json_doc, const std::string& file) {
  const JsonNode doc(json_doc, file);
  doc.RequireObject();
  doc.AllowOnly({"format", "name", "bounds", "start", "walls", "obstacles", "fences", "terrain", "generator"});
  const JsonNode format = doc.At("format");
  if (format.String() != kScenarioFormat) format.Fail(std::string("expected \"") + kScenarioFormat + "\"");

  ScenarioSpec spec;
  if (doc.Has("generator")) {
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
    const JsonNode s = doc.At("start");
    s.AllowOnly({"x", "y", "theta"});
    spec.start = {s.At("x").Number(), s.At("y").Number(), s.Has("theta") ? s.At("theta").Number() : 0.0};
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
    t.AllowOnly({"resolution_m", "default", "regions"});
    if (t.Has("resolution_m")) spec.terrain_resolution_m = t.At("resolution_m").InRange(0.05, 5.0);
    if (t.Has("default")) {
      t.At("default").AllowOnly({"slope_rad", "step_m", "roughness_m"});
      spec.terrain_default = ReadFeatures(t.At("default"), {});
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
  if (size.x > kMaxExtent_m || size.y > kMaxExtent_m) doc.At("bounds").Fail("world larger than 5 km");
  spec.source = json_doc;
  return spec;
}

nlohmann::json ScenarioToJson(const ScenarioSpec& spec) {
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
            {"regions", regions}}}};
}

ScenarioSpec ScenarioFromSource(const nlohmann::json& source, const std::string& origin) {
  return ParseScenario(source, origin);
}

ScenarioSpec LoadScenario(const std::string& name_or_path) {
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
  return ParseScenario(ReadJsonFile(name_or_path), name_or_path);
}

}  // namespace mldm::sim
