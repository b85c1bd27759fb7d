// FNV-1a 64: the store's checksum for checkpoint files, result-log records and spec hashes.
// A single changed byte always changes the hash (each step is a bijection of the state);
// it is not a defence against deliberate tampering.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace lfdem::store {

inline constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;

// Continues a running hash: fnv1a64(b, fnv1a64(a)) == fnv1a64(a + b).
inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = kFnvOffset) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// "fnv1a64:<16 lowercase hex>"
std::string fnv1a64_hex(std::string_view bytes);
std::string format_fnv1a64(std::uint64_t h);

}  // namespace lfdem::store
