// The episode-log reader (mldm-ast/episode-log@1, docs/FORMATS.md), then the scenario rebuilt
// from the log's source, as `render` and `view` do.
#include "sim/episode_log.h"
#include "sim/scenario.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const std::string path = fuzz::WriteScratch("episode.json", {reinterpret_cast<const char*>(data), size});
  return fuzz::Expect([&] {
    const sim::EpisodeLog log = sim::ReadEpisodeLog(path);
    const sim::ScenarioSpec spec = sim::ScenarioFromSource(log.scenario_source, path);
  });
}
