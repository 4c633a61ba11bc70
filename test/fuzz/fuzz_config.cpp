// The configuration reader (mldm-ast/config@1, docs/CONFIG.md) and --set parsing, as
// MakeSetup applies them: the file, then each assignment, then the checks. The input is the
// file, a NUL byte, and one --set assignment a line (no NUL: the file alone).
#include <sstream>
#include <vector>

#include "ast/solver.h"
#include "search/configuration.h"
#include "test/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mldm;
  const auto [file, set_lines] = fuzz::SplitAtNul(data, size);
  const std::string path = fuzz::WriteScratch("config.json", file);
  std::vector<std::string> sets;
  std::istringstream lines{std::string(set_lines)};
  for (std::string line; std::getline(lines, line);) sets.push_back(line);
  return fuzz::Expect([&] {
    Configuration config;
    ast::SolverConfig solver;
    ast::RegisterSolverConfig(config.registry, solver);
    config.Load(path, sets);
    solver.Validate();
  });
}
