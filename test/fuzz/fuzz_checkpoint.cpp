// The campaign checkpoint reader (mldm-ast/search-checkpoint@1, docs/FORMATS.md), as `search`
// resuming a campaign reads it, through the file.
#include "search/checkpoint.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const std::string path = fuzz::WriteScratch("checkpoint.json", {reinterpret_cast<const char*>(data), size});
  return fuzz::Expect([&] { const search::Checkpoint c = search::ReadCheckpoint(path); });
}
