// The occupancy-map reader (a map_server YAML and its PGM or PNG image, docs/FORMATS.md), then
// the world made from the map, as `--scenario MAP.yaml` does. The input is the YAML, a NUL
// byte, and the image, which is written as both map.pgm and map.png beside the YAML.
#include "sim/params.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const auto [yaml, image] = fuzz::SplitAtNul(data, size);
  fuzz::WriteScratch("map.pgm", image);
  fuzz::WriteScratch("map.png", image);
  const std::string path = fuzz::WriteScratch("map.yaml", yaml);
  return fuzz::Expect([&] {
    sim::ScenarioSpec spec = sim::LoadScenario(path);
    // The world is built only when its coverage grid has at most 250 000 cells. A larger one
    // (up to the 25 million of the limit, tested in Limits) is bounded work, about a second in
    // a Release build, but tens of seconds under this build's instrumentation: each such input
    // would trip the 20 s time-out that is there to catch hangs, and slow the fuzzing a
    // hundredfold (the long run's first attempt, 91 executions a second).
    const sim::SimParams params;
    const double cells = (spec.bounds_max.x - spec.bounds_min.x) * (spec.bounds_max.y - spec.bounds_min.y) /
                         (params.coverage.resolution_m * params.coverage.resolution_m);
    if (cells > 250000) return;
    const sim::World world(std::move(spec), params);
  });
}
