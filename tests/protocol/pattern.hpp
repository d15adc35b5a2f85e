// Deterministic test arrays that C++ and Python build identically (coupler_protocol/python/tests/
// peer.py), with special values so that bit-for-bit transport is checked, NaN payload included.
#pragma once
#include <cstdint>
#include <cstring>
#include <vector>

namespace hf::cp::test {

inline double pattern_value(std::uint64_t i, std::uint64_t c, std::uint64_t window,
                            std::uint64_t salt) {
  if (c == 0 && i < 4) {
    const std::uint64_t bits[4] = {0x8000000000000000ull, 0x0000000000000001ull,
                                   0x7fefffffffffffffull, 0x7ff8000000000123ull};
    double v;
    std::memcpy(&v, &bits[i], sizeof v);
    return v;
  }
  return double((i * 131 + window * 17 + c * 7 + salt * 1009) % 1000003) / 1024.0 - 400.0;
}

inline std::vector<double> pattern(std::uint64_t n, int components, std::uint64_t window,
                                   std::uint64_t salt) {
  std::vector<double> v(n * components);
  for (std::uint64_t i = 0; i < n; ++i)
    for (int c = 0; c < components; ++c) v[i * components + c] = pattern_value(i, c, window, salt);
  return v;
}

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 8) == 0);
}

} // namespace hf::cp::test
