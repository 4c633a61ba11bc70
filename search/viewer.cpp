#include "search/viewer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "ast/trace.h"
#include "search/robot_system.h"
#include "sim/episode_log.h"
#include "sim/input.h"
#include "sim/terrain.h"

namespace mldm::search {

namespace {

// Rounded for the page: positions to the centimetre, times to the millisecond.
double R2(double v) { return std::round(v * 100.0) / 100.0; }
double R3(double v) { return std::round(v * 1000.0) / 1000.0; }
double R4(double v) { return std::round(v * 10000.0) / 10000.0; }

nlohmann::json ShapeJson(const sim::Shape& shape, const char* kind) {
  if (const auto* c = std::get_if<sim::Circle>(&shape)) return {{"k", kind}, {"circle", {R2(c->center.x), R2(c->center.y), R2(c->radius)}}};
  const std::vector<sim::Vec2>* pts = nullptr;
  bool closed = true;
  if (const auto* p = std::get_if<sim::Polygon>(&shape)) pts = &p->points;
  if (const auto* ch = std::get_if<sim::Chain>(&shape)) {
    pts = &ch->points;
    closed = ch->closed;
  }
  nlohmann::json flat = nlohmann::json::array();
  for (const sim::Vec2 p : *pts) {
    flat.push_back(R2(p.x));
    flat.push_back(R2(p.y));
  }
  return {{"k", kind}, {"pts", std::move(flat)}, {"closed", closed}, {"solid", std::holds_alternative<sim::Polygon>(shape)}};
}

nlohmann::json EvalJson(const nlohmann::json& e) {
  nlohmann::json out = {{"found", e.value("found", false)}};
  for (const char* k : {"U", "h", "J", "D", "P"})
    if (e.contains(k) && e[k].is_number()) out[k] = R4(e[k].get<double>());
    else out[k] = nullptr;
  return out;
}

}  // namespace

nlohmann::json EpisodeViewData(const Case& c, const std::string& file) {
  if (c.system.kind != "robot") throw sim::InputError(file, "system.kind", c.system.kind, "the viewer plays robot cases only");
  std::unique_ptr<System> system = MakeCaseSystem(c, file);
  auto& robot = dynamic_cast<RobotSystem&>(*system);
  robot.StartRecording(true);
  robot.Reset(c.trace.reset_seed);
  const sim::World& world = robot.world();
  nlohmann::json disturbances = nlohmann::json::array();
  nlohmann::json bias = nlohmann::json::array();
  for (std::size_t k = 0; k < c.trace.actions.size(); ++k) {
    const double t0 = robot.episode().time_s(world);
    const ast::StepResult r =
        c.trace.proposals.empty() ? robot.Step(c.trace.actions[k]) : robot.StepUnder(c.trace.actions[k], c.trace.proposals[k]);
    nlohmann::json d = robot.DescribeLastDisturbance();
    bias.push_back({R3(t0), R3(d["terrain_bias"].get<double>())});
    for (auto& e : d["events"]) {
      e["t"] = R3(t0);
      for (const char* key : {"dx", "dy", "dtheta", "x", "y", "pick"})
        if (e.contains(key)) e[key] = R3(e[key].get<double>());
      disturbances.push_back(e);
    }
    if (r.done) break;
  }
  const sim::EpisodeLog log = robot.Log();

  nlohmann::json out;
  const sim::ScenarioSpec& sc = world.scenario();
  out["scenario"] = sc.name;
  out["planner"] = log.summary.value("planner", "");
  out["bounds"] = {R2(sc.bounds_min.x), R2(sc.bounds_min.y), R2(sc.bounds_max.x), R2(sc.bounds_max.y)};
  nlohmann::json shapes = nlohmann::json::array();
  for (const auto& s : sc.walls) shapes.push_back(ShapeJson(s, "wall"));
  for (const auto& s : sc.obstacles) shapes.push_back(ShapeJson(s, "obstacle"));
  for (const auto& s : sc.fences) shapes.push_back(ShapeJson(s, "fence"));
  out["shapes"] = std::move(shapes);

  // Terrain: one character a cell, in cell order: '!' lethal ground, else the true risk in 64
  // levels, kRiskLevels[round(63 r)].
  static constexpr char kRiskLevels[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const sim::TerrainField& terrain = world.terrain();
  const sim::GridSpec& tg = terrain.grid();
  std::string cells_text(tg.size(), 'A');
  for (int y = 0; y < tg.ny; ++y)
    for (int x = 0; x < tg.nx; ++x) {
      const double r = sim::TrueRisk(terrain.FeaturesAtCell(x, y), world.params().terrain_sensor.risk);
      cells_text[tg.Index(x, y)] = terrain.LethalCell(x, y) ? '!' : kRiskLevels[std::lround(63.0 * std::clamp(r, 0.0, 1.0))];
    }
  out["terrain"] = {{"origin", {R3(tg.origin.x), R3(tg.origin.y)}}, {"res", tg.resolution_m}, {"nx", tg.nx}, {"ny", tg.ny},
                    {"cells", std::move(cells_text)}};

  // Samples, column by column; and the time each coverage cell was first covered, replayed
  // from the sampled true poses as the simulator covers (sim::ReplayCoverage).
  nlohmann::json t = nlohmann::json::array(), xs = t, ys = t, th = t, ex = t, ey = t, eth = t, cov = t;
  for (const auto& s : log.samples) {
    t.push_back(R3(s.time_s));
    xs.push_back(R2(s.truth.x));
    ys.push_back(R2(s.truth.y));
    th.push_back(R3(s.truth.theta));
    ex.push_back(R2(s.estimate.x));
    ey.push_back(R2(s.estimate.y));
    eth.push_back(R3(s.estimate.theta));
    cov.push_back(R2(s.covered_m2));
  }
  out["samples"] = {{"t", t}, {"x", xs}, {"y", ys}, {"th", th}, {"ex", ex}, {"ey", ey}, {"eth", eth}, {"cov", cov}};
  const sim::GridSpec& cg = world.coverage_grid();
  const std::vector<double> first = sim::FirstCoveredTimes(world, log);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < first.size(); ++k)
    if (!std::isnan(first[k])) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return first[a] < first[b]; });
  nlohmann::json cells = nlohmann::json::array();
  for (std::size_t k : order) cells.push_back({static_cast<int>(k), R3(first[k])});
  // The free space (reachable cells of the coverage grid), run-length coded as the log's
  // coverage record is (sim::RunLengths).
  const nlohmann::json runs = sim::RunLengths(world.free_cells());
  out["coverage"] = {{"origin", {R3(cg.origin.x), R3(cg.origin.y)}}, {"res", cg.resolution_m}, {"nx", cg.nx}, {"ny", cg.ny},
                     {"cells", std::move(cells)}, {"free_runs", runs}};

  // Planning cycles: Algorithm 1's terms for both policies, the choice and its reason, the
  // chosen policy's A* path, the frontiers and the global IRM.
  nlohmann::json decisions = nlohmann::json::array();
  for (const auto& rec : log.extra) {
    if (rec.value("type", "") != "decision") continue;
    nlohmann::json d = {{"t", R3(rec.value("t", 0.0))}, {"chosen", rec.value("chosen", "")}, {"reason", rec.value("reason", "")},
                        {"local", EvalJson(rec.value("local", nlohmann::json::object()))},
                        {"global", EvalJson(rec.value("global", nlohmann::json::object()))},
                        {"path", rec.value("astar", nlohmann::json::array())},
                        {"frontiers", rec.value("frontiers", nlohmann::json::array())},
                        {"irm", rec.value("irm", nlohmann::json::object())}};
    decisions.push_back(std::move(d));
  }
  out["decisions"] = std::move(decisions);
  out["disturbances"] = std::move(disturbances);
  out["terrain_bias"] = std::move(bias);
  const EventInfo ev = robot.Event();
  out["failure"] = ev.happened ? nlohmann::json{{"kind", ev.kind}, {"t", R3(ev.time_s)}, {"x", R2(ev.x)}, {"y", R2(ev.y)}} : nlohmann::json(nullptr);
  out["end_s"] = R3(log.samples.empty() ? 0.0 : log.samples.back().time_s);
  out["log_likelihood"] = R2(c.trace.log_likelihood);
  out["reset_seed"] = std::to_string(c.trace.reset_seed);
  out["steps"] = c.trace.actions.size();
  return out;
}

}  // namespace mldm::search
