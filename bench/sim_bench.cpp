// Micro-benchmarks of the simulator (docs/PERFORMANCE.md lists the figures and commands).
#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <string>
#include <numbers>
#include <vector>

#include "planner/controller.h"
#include "sim/episode.h"
#include "sim/input.h"
#include "sim/world.h"

namespace {

using namespace mldm;

const sim::World& WorldFor(const std::string& name) {
  static std::map<std::string, std::unique_ptr<sim::World>> cache;
  auto& w = cache[name];
  if (!w) w = std::make_unique<sim::World>(sim::LoadScenario(name), sim::SimParams{});
  return *w;
}

const char* kFamilies[] = {"subway", "maze", "cave"};

// One 360-beam, 20 m scan from poses along a wander trajectory.
void BM_Scan360(benchmark::State& state) {
  const sim::World& w = WorldFor(kFamilies[state.range(0)]);
  planner::WanderController c(1, w.params().robot);
  sim::EpisodeState s = sim::Reset(w, 1);
  std::vector<sim::Pose2> poses;
  bool scanned = true;
  for (int i = 0; i < 2400; ++i) {
    scanned = sim::Step(w, s, c.Command(w, s, scanned)).scanned;
    if (i % 8 == 0) poses.push_back(s.robot.pose);
  }
  std::vector<float> ranges(360);
  std::size_t k = 0;
  for (auto _ : state) {
    w.Scan(poses[k++ % poses.size()], 20.0, ranges);
    benchmark::DoNotOptimize(ranges.data());
  }
  state.SetLabel(kFamilies[state.range(0)]);
  state.SetItemsProcessed(state.iterations() * 360);
}
BENCHMARK(BM_Scan360)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The same scan through Box2D's ray cast, for comparison.
void BM_Scan360Box2d(benchmark::State& state) {
  const sim::World& w = WorldFor(kFamilies[state.range(0)]);
  const sim::Pose2 p = w.scenario().start;
  for (auto _ : state) {
    double sum = 0;
    for (int i = 0; i < 360; ++i) sum += w.CastRayBox2d(p.position(), p.theta + sim::World::BeamAngle(i, 360), 20.0, false);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(kFamilies[state.range(0)]);
}
BENCHMARK(BM_Scan360Box2d)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// One simulated minute of driving (20 Hz physics, 5 Hz LiDAR + coverage, 2.5 Hz terrain
// sensing, contact and clearance every tick) along a recorded command sequence: the
// simulator alone, no planner or controller in the loop.
void BM_SimMinute(benchmark::State& state) {
  const sim::World& w = WorldFor(kFamilies[state.range(0)]);
  planner::WanderController c(1, w.params().robot);
  sim::EpisodeState s = sim::Reset(w, 1);
  std::vector<sim::VelocityCommand> cmds;
  bool scanned = true;
  for (int i = 0; i < 1200; ++i) {
    cmds.push_back(c.Command(w, s, scanned));
    scanned = sim::Step(w, s, cmds.back()).scanned;
  }
  for (auto _ : state) {
    sim::EpisodeState e = sim::Reset(w, 1);
    for (const auto& cmd : cmds) sim::Step(w, e, cmd);
    benchmark::DoNotOptimize(e.robot.pose.x);
  }
  state.SetLabel(kFamilies[state.range(0)]);
  state.counters["real_time_factor"] = benchmark::Counter(60.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimMinute)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_FootprintClearance(benchmark::State& state) {
  const sim::World& w = WorldFor("cave");
  const sim::OrientedBox box = w.Footprint(w.scenario().start);
  for (auto _ : state) benchmark::DoNotOptimize(w.FootprintClearance(box, 2.0));
}
BENCHMARK(BM_FootprintClearance);

void BM_Snapshot(benchmark::State& state) {
  const sim::World& w = WorldFor("cave");
  sim::EpisodeState s = sim::Reset(w, 1);
  for (auto _ : state) {
    sim::EpisodeState copy = s;
    benchmark::DoNotOptimize(copy.tick);
  }
}
BENCHMARK(BM_Snapshot)->Unit(benchmark::kMicrosecond);

void BM_BuildWorld(benchmark::State& state) {
  const sim::ScenarioSpec spec = sim::LoadScenario(kFamilies[state.range(0)]);
  for (auto _ : state) {
    sim::World w(spec, sim::SimParams{});
    benchmark::DoNotOptimize(w.FreeAreaM2());
  }
  state.SetLabel(kFamilies[state.range(0)]);
}
BENCHMARK(BM_BuildWorld)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

// One episode-log line (a trajectory sample, as ReadEpisodeLog parses a line at a time) through
// sim::ParseJsonText, which checks the nesting depth with a callback on every value, against
// nlohmann's parser alone: what the depth limit costs (docs/RELIABILITY.md, "Limits").
const std::string kLogLine =
    R"({"type":"sample","t":12.5,"x":3.25,"y":-1.75,"theta":0.7853981633974483,"ex":3.2611,"ey":-1.7402,)"
    R"("etheta":0.7791,"v":0.48,"covered_m2":142.0625})";

void BM_ParseLogLineChecked(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(mldm::sim::ParseJsonText(kLogLine, "bench"));
}
BENCHMARK(BM_ParseLogLineChecked);

void BM_ParseLogLineUnchecked(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(kLogLine));
}
BENCHMARK(BM_ParseLogLineUnchecked);

BENCHMARK_MAIN();
