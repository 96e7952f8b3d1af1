#pragma once
// FNV-1a, 64 bits: the change detector behind the batch's and the options' fingerprints (a few
// kilobytes to megabytes of input, no adversary), not a cryptographic hash.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace ph {

struct Fnv1a64 {
  uint64_t state = 1469598103934665603ull;
  void add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) state = (state ^ p[i]) * 1099511628211ull;
  }
  void add(std::string_view s) { add(s.data(), s.size()); }
  std::string hex() const {
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(state));
    return out;
  }
};

}  // namespace ph
