#include "search/system.h"

#include <cstdio>

namespace mldm::search {

std::string FingerprintHex(std::uint64_t fingerprint) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(fingerprint));
  return text;
}

}  // namespace mldm::search
