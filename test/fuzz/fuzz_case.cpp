// The case reader (mldm-ast/case@1, docs/FORMATS.md), then the case's system made and checked
// against the case, as `replay` does before it steps.
#include "search/case.h"
#include "sim/input.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  return fuzz::Expect([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const search::Case c = search::ParseCase(sim::ParseJsonText(text, "case.json"), "case.json");
    const auto system = search::MakeCaseSystem(c, "case.json");
  });
}
