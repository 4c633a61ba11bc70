// The scenario reader (mldm-ast/scenario@1, docs/FORMATS.md), then the world built from it, as
// every command that takes --scenario FILE does. Scenarios may name maps relative to their own
// folder: a small valid map, map.yaml and map.pgm (a 40 x 30 room), is there for them.
#include <string>

#include "sim/params.h"
#include "sim/scenario.h"
#include "sim/world.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string pgm = "P5\n40 30\n255\n";
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) pgm += (x == 0 || x == 39 || y == 0 || y == 29 || (x == 20 && y < 20)) ? '\0' : '\xfe';
  mldm::fuzz::WriteScratch("map.pgm", pgm);
  mldm::fuzz::WriteScratch("map.yaml", "image: map.pgm\nresolution: 0.25\norigin: [-5.0, -3.75, 0.0]\nnegate: 0\n"
                                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  return fuzz::Expect([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const nlohmann::json doc = sim::ParseJsonText(text, "scenario.json");
    sim::ScenarioSpec spec = sim::ParseScenario(doc, "scenario.json", fuzz::Scratch().string());
    const sim::World world(std::move(spec), sim::SimParams{});
  });
}
