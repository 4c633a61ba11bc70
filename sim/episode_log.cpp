#include "sim/episode_log.h"

#include <algorithm>

#include <limits>

#include <cmath>

#include <fstream>
#include <sstream>

#include "sim/input.h"

namespace mldm::sim {

TrajectorySample SampleOf(const World& world, const EpisodeState& s) {
  return {s.time_s(world), s.robot.pose, s.estimated_pose, s.robot.v_mps, s.coverage.CoveredM2()};
}

namespace {
// Replays the samples up to until_s; `after(sample, new_cells)` follows each scan.
template <typename F>
CoverageMap Replay(const World& world, const EpisodeLog& log, double until_s, F after) {
  CoverageMap cov(world.coverage_grid());
  std::vector<float> ranges(static_cast<std::size_t>(world.params().lidar.beams));
  for (const auto& smp : log.samples) {
    if (smp.time_s > until_s) break;
    world.Scan(smp.truth, world.params().lidar.range_m, ranges);
    after(smp, cov, cov.Update(smp.truth, ranges, world.params().coverage.radius_m));
  }
  return cov;
}
}  // namespace

CoverageMap ReplayCoverage(const World& world, const EpisodeLog& log, double until_s) {
  return Replay(world, log, until_s, [](const TrajectorySample&, const CoverageMap&, std::size_t) {});
}

std::vector<double> FirstCoveredTimes(const World& world, const EpisodeLog& log) {
  const GridSpec& g = world.coverage_grid();
  const double radius = world.params().coverage.radius_m;
  std::vector<double> first(g.size(), std::numeric_limits<double>::quiet_NaN());
  Replay(world, log, std::numeric_limits<double>::infinity(), [&](const TrajectorySample& s, const CoverageMap& cov, std::size_t added) {
    if (added == 0) return;
    // New cells lie within the coverage radius of the pose (and a cell for rounding).
    const int x0 = std::max(0, g.CellX(s.truth.x - radius) - 1), x1 = std::min(g.nx - 1, g.CellX(s.truth.x + radius) + 1);
    const int y0 = std::max(0, g.CellY(s.truth.y - radius) - 1), y1 = std::min(g.ny - 1, g.CellY(s.truth.y + radius) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (std::isnan(first[g.Index(x, y)]) && cov.Covered(x, y)) first[g.Index(x, y)] = s.time_s;
  });
  return first;
}

nlohmann::json RunLengths(const std::vector<std::uint8_t>& cells) {
  nlohmann::json runs = nlohmann::json::array();
  bool current = false;
  std::size_t run = 0;
  for (std::uint8_t c : cells) {
    if ((c != 0) != current) {
      runs.push_back(run);
      run = 0;
      current = c != 0;
    }
    ++run;
  }
  runs.push_back(run);
  return runs;
}

void CaptureCoverage(const EpisodeState& s, EpisodeLog& log) {
  const GridSpec& g = s.coverage.grid();
  log.coverage_grid = g;
  log.covered.assign(g.size(), 0);
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) log.covered[g.Index(x, y)] = s.coverage.Covered(x, y) ? 1 : 0;
}

void WriteEpisodeLog(const std::string& path, const EpisodeLog& log) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    const GridSpec& g = log.coverage_grid;
    out << nlohmann::json{{"format", kEpisodeLogFormat},
                          {"scenario", log.scenario_source},
                          {"seed", log.seed},
                          {"controller", log.controller}}
               .dump()
        << '\n';
    for (const auto& s : log.samples)
      out << nlohmann::json{{"type", "sample"},        {"t", s.time_s},          {"x", s.truth.x},
                            {"y", s.truth.y},          {"theta", s.truth.theta}, {"ex", s.estimate.x},
                            {"ey", s.estimate.y},      {"etheta", s.estimate.theta}, {"v", s.v_mps},
                            {"covered_m2", s.covered_m2}}
                 .dump()
          << '\n';
    for (const auto& e : log.events)
      out << nlohmann::json{{"type", "event"}, {"kind", EventName(e.kind)}, {"time_s", e.time_s}, {"x", e.where.x}, {"y", e.where.y}}
                 .dump()
          << '\n';
    for (const auto& x : log.extra) out << x.dump() << '\n';
    // Coverage as run lengths of alternating uncovered / covered cells, starting uncovered.
    const nlohmann::json runs = RunLengths(log.covered);
    out << nlohmann::json{{"type", "coverage"},
                          {"origin", {g.origin.x, g.origin.y}},
                          {"resolution_m", g.resolution_m},
                          {"nx", g.nx},
                          {"ny", g.ny},
                          {"runs", runs}}
               .dump()
        << '\n';
    out << nlohmann::json{{"type", "summary"}, {"summary", log.summary}}.dump() << '\n';
  });
}

EpisodeLog ReadEpisodeLog(const std::string& path) {
  RequireFileAtMost(path, kMaxLogFileBytes);
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "", "no such file");
  EpisodeLog log;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    const nlohmann::json j = ParseJsonText(line, where);
    const JsonNode n(j, where);
    n.RequireObject();
    if (!header) {
      const JsonNode f = n.At("format");
      if (f.String() != kEpisodeLogFormat) f.Fail(std::string("expected \"") + kEpisodeLogFormat + "\"");
      log.scenario_source = n.At("scenario").json();
      log.seed = n.At("seed").Seed();
      log.controller = n.Has("controller") ? n.At("controller").String() : "";
      header = true;
      continue;
    }
    const std::string type = n.At("type").String();
    if (type == "sample") {
      TrajectorySample s;
      s.time_s = n.At("t").Number();
      s.truth = {n.At("x").Number(), n.At("y").Number(), n.At("theta").Number()};
      s.estimate = {n.At("ex").Number(), n.At("ey").Number(), n.At("etheta").Number()};
      s.v_mps = n.At("v").Number();
      s.covered_m2 = n.At("covered_m2").Number();
      log.samples.push_back(s);
    } else if (type == "event") {
      const std::string kind = n.At("kind").String();
      Event e{EventKind::kCollision, n.At("time_s").Number(), {n.At("x").Number(), n.At("y").Number()}};
      if (kind == "hazard") e.kind = EventKind::kHazard;
      else if (kind != "collision") n.At("kind").Fail("unknown event kind");
      log.events.push_back(e);
    } else if (type == "coverage") {
      GridSpec g;
      const JsonNode o = n.At("origin");
      if (o.Size() != 2) o.Fail("expected [x, y]");
      g.origin = {o.Index(0).Number(), o.Index(1).Number()};
      g.resolution_m = n.At("resolution_m").Positive();
      g.nx = static_cast<int>(n.At("nx").Integer(1, 1 << 16));
      g.ny = static_cast<int>(n.At("ny").Integer(1, 1 << 16));
      log.coverage_grid = g;
      log.covered.assign(g.size(), 0);
      const JsonNode runs = n.At("runs");
      std::size_t pos = 0;
      for (std::size_t i = 0; i < runs.Size(); ++i) {
        const auto len = static_cast<std::size_t>(runs.Index(i).Integer(0, static_cast<std::int64_t>(g.size())));
        if (pos + len > g.size()) runs.Index(i).Fail("run lengths exceed the grid");
        if (i % 2 == 1) std::fill(log.covered.begin() + static_cast<std::ptrdiff_t>(pos),
                                  log.covered.begin() + static_cast<std::ptrdiff_t>(pos + len), 1);
        pos += len;
      }
    } else if (type == "summary") {
      log.summary = n.At("summary").json();
    } else {
      log.extra.push_back(j);
    }
  }
  if (!header) throw InputError(path, "", "", "empty episode log");
  return log;
}

}  // namespace mldm::sim
