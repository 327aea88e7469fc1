// The FNV-1a (Fowler-Noll-Vo) 64-bit hash: the configuration's hash and identity
// (docs/design.md §7), and the content of the data files a configuration names.
#pragma once

#include <cstdint>
#include <string_view>

namespace poltrack {

inline std::uint64_t fnv1a(std::string_view s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace poltrack
