#include "search/picture.h"

#include <functional>

#include <algorithm>
#include <cstdio>

#include "search/robot_system.h"
#include "search/walk1d_system.h"
#include "sim/chart.h"

namespace mldm::search {

namespace {

// The case replayed on `system` from its reset: `value()` at the start and after each step,
// against the step.
sim::ChartSeries ReplaySeries(System& system, const Case& c, const std::string& name, const std::function<double()>& value) {
  sim::ChartSeries series{name, {}, {}, {}, {}};
  system.Reset(c.trace.reset_seed);
  series.x.push_back(0.0);
  series.y.push_back(value());
  for (std::size_t t = 0; t < c.trace.actions.size(); ++t) {
    const ast::StepResult r =
        c.trace.proposals.empty() ? system.Step(c.trace.actions[t]) : system.StepUnder(c.trace.actions[t], c.trace.proposals[t]);
    series.x.push_back(static_cast<double>(t + 1));
    series.y.push_back(value());
    if (r.done) break;
  }
  return series;
}

}  // namespace

void DrawCase(System& system, const Case& c, const std::string& name, const std::string& out, sim::RenderOptions options,
              bool fit_episode, double margin_m) {
  char what[256];
  if (c.system.kind != "robot" && c.system.kind != "walk1d")
    std::snprintf(what, sizeof what, "%s at step %g, log-likelihood %.2f", c.trace.event_kind.c_str(), c.event.time_s,
                  c.trace.log_likelihood);
  else if (c.system.kind == "walk1d")
    std::snprintf(what, sizeof what, "%s at step %g, x = %.2f, log-likelihood %.2f", c.trace.event_kind.c_str(),
                  c.event.time_s, c.event.x, c.trace.log_likelihood);
  else
    std::snprintf(what, sizeof what, "%s at t = %.1f s, (%.1f, %.1f) m, log-likelihood %.2f", c.trace.event_kind.c_str(),
                  c.event.time_s, c.event.x, c.event.y, c.trace.log_likelihood);
  if (c.system.kind == "walk1d") {
    auto& walk = dynamic_cast<Walk1dSystem&>(system);
    sim::ChartSeries values = ReplaySeries(walk, c, "x", [&walk] { return walk.x(); });
    const double h = walk.params().horizon, th = walk.params().threshold;
    sim::LineChart chart;
    chart.title = options.title.empty() ? name : options.title;
    chart.title.append(": ").append(what);
    chart.x_label = std::string("step");  // not from a char* (a false -Wrestrict of GCC 12)
    chart.y_label = std::string("x");
    chart.series.push_back(std::move(values));
    chart.series.push_back({"+threshold", {0.0, h}, {th, th}, {}, {}});
    chart.series.push_back({"-threshold", {0.0, h}, {-th, -th}, {}, {}});
    chart.series.push_back({"failure", {c.event.time_s, c.event.time_s}, {0.0, c.event.x}, {}, {}});
    sim::WriteChart(chart, out);
  } else if (c.system.kind != "robot") {
    // Any other system (a plugin's): its distance to failure along the episode, which reaches 0
    // at the failure (ast::Simulation::Distance).
    sim::ChartSeries distance = ReplaySeries(system, c, "distance to failure", [&system] { return system.Distance(); });
    sim::LineChart chart;
    chart.title = options.title.empty() ? name : options.title;
    chart.title.append(": ").append(c.system.kind).append(", ").append(what);
    chart.x_label = std::string("step");
    chart.y_label = std::string("distance to failure");
    chart.series.push_back(std::move(distance));
    sim::WriteChart(chart, out);
  } else {
    auto& robot = dynamic_cast<RobotSystem&>(system);
    robot.StartRecording();
    ast::Replay(robot, c.trace);
    const sim::EpisodeLog log = robot.Log();
    const bool has_region = options.region_hi.x > options.region_lo.x && options.region_hi.y > options.region_lo.y;
    if (fit_episode && !has_region && !log.samples.empty()) {
      sim::Vec2 lo = log.samples.front().truth.position(), hi = lo;
      for (const auto& s : log.samples) {
        const sim::Vec2 p = s.truth.position();
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
      }
      options.region_lo = {lo.x - margin_m, lo.y - margin_m};
      options.region_hi = {hi.x + margin_m, hi.y + margin_m};
    }
    if (options.title.empty()) options.title = std::string(name).append(": ").append(what);  // a title given is used as it is
    sim::Render(robot.world(), &log, out, options);
  }
}

}  // namespace mldm::search
