// Shared by the libFuzzer targets (docs/RELIABILITY.md). Each target feeds its input to one
// reader. The contract under test: bad input of any kind ends in a sim::InputError (the
// command line's one line and exit 2). Any other exception, a crash, a sanitizer report, a leak
// or a time-out is a finding. So the targets catch InputError alone: anything else reaches
// libFuzzer, which reports it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "sim/input.h"

namespace mldm::fuzz {

// A directory of this process's own, made once (under /dev/shm when it exists: the readers
// that take paths are fed through files, and memory is faster than a disk).
inline const std::filesystem::path& Scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    std::string pattern = (base / "mldm-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();
    std::filesystem::path made(pattern);
    std::atexit([] { std::error_code ec; std::filesystem::remove_all(Scratch(), ec); });
    return made;
  }();
  return dir;
}

// Writes `bytes` to Scratch()/name and returns the path.
inline std::string WriteScratch(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = Scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) std::abort();
  return p.string();
}

// The input cut in two at the first NUL byte: what comes before it, and what after (empty when
// there is none). Targets with two inputs (a YAML and its image, a configuration file and --set
// lines) take them this way.
inline std::pair<std::string_view, std::string_view> SplitAtNul(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = all.find('\0');
  if (nul == std::string_view::npos) return {all, {}};
  return {all.substr(0, nul), all.substr(nul + 1)};
}

// Runs `read`; an InputError is the expected end of bad input.
template <typename F>
int Expect(F&& read) {
  try {
    read();
  } catch (const sim::InputError&) {
  }
  return 0;
}

}  // namespace mldm::fuzz
