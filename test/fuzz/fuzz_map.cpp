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
    const sim::World world(std::move(spec), sim::SimParams{});
  });
}
