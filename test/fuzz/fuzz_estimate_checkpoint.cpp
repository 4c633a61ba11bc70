// The estimate checkpoint reader (mldm-ast/estimate-checkpoint@2, docs/FORMATS.md), as
// `estimate --resume` reads it, through the file; then, for a walk1d estimate small enough, the
// estimate resumed from its journal, every record decoded and checked.
#include "search/estimate_checkpoint.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const std::string path = fuzz::WriteScratch("estimate.jsonl", {reinterpret_cast<const char*>(data), size});
  return fuzz::Expect([&] {
    search::EstimateCheckpoint c = search::ReadEstimateCheckpoint(path);
    const search::SystemSpec& spec = c.systems.front();
    if (c.systems.size() > 2 || spec.kind != "walk1d" || c.config.budget.sim_steps > 20000 ||
        !spec.configuration.contains("horizon") || !spec.configuration["horizon"].is_number_integer() ||
        spec.configuration["horizon"].get<std::int64_t>() > 100 ||
        c.config.ams_particles > 50 || c.config.ams_runs > 20 || c.config.ce_population > 200 || c.config.ams_bootstrap > 4000)
      return;
    ast::SimulationFactories systems;
    for (const auto& s : c.systems) {
      auto f = std::make_shared<const search::SystemFactory>(s, path);
      systems.push_back([f]() -> std::unique_ptr<ast::Simulation> { return f->Make(); });
    }
    c.config.threads = 1;
    ast::EstimateHooks hooks;
    hooks.journal = &c.journal;
    ast::EstimateFailureProbability(systems, c.config, hooks);
  });
}
