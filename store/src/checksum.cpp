#include "lfdem/store/checksum.hpp"

#include <cstdio>

namespace lfdem::store {

std::string format_fnv1a64(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string fnv1a64_hex(std::string_view bytes) { return format_fnv1a64(fnv1a64(bytes)); }

}  // namespace lfdem::store
