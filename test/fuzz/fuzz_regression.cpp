// A regression suite's file (a case with regression.expect, docs/REGRESSION.md), as
// `regress check` and `regress add` read it: the case, its expectation, its suite name and its
// outcome text; then, for walk1d cases (whose replay takes microseconds), the check itself.
#include "search/regression.h"
#include "search/system.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const std::string path = fuzz::WriteScratch("suite-case.json", {reinterpret_cast<const char*>(data), size});
  return fuzz::Expect([&] {
    const search::Case c = search::ReadCase(path);
    if (c.expect.empty()) return;
    const std::string name = search::RegressionFileName(c);
    const std::string outcome = search::RecordedOutcomeText(c);
    if (!search::SameReplayInputs(c, c)) std::abort();  // a case replays the same inputs as itself
    if (c.system.kind != "walk1d" || c.trace.actions.size() > 1000) return;
    const auto system = search::MakeCaseSystem(c, path);
    const search::ExpectationCheck check = search::CheckExpectation(*system, c);
    (void)check;
  });
}
