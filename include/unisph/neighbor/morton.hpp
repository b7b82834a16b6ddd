#pragma once
/// Morton (Z-order) codes of cell coordinates, used to number grid cells so that cells close
/// in space are close in memory.
#include <array>
#include <cstdint>

namespace unisph {

/// Spreads the low 21 bits of v so that there are two zero bits between consecutive bits.
inline std::uint64_t morton_spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// Spreads the low 32 bits of v with one zero bit between consecutive bits.
inline std::uint64_t morton_spread2(std::uint64_t v) {
  v &= 0xffffffffULL;
  v = (v | v << 16) & 0x0000ffff0000ffffULL;
  v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
  v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | v << 2) & 0x3333333333333333ULL;
  v = (v | v << 1) & 0x5555555555555555ULL;
  return v;
}

template <int Dim>
std::uint64_t morton_code(const std::array<std::int64_t, Dim>& c) {
  if constexpr (Dim == 2) return morton_spread2(std::uint64_t(c[0])) | morton_spread2(std::uint64_t(c[1])) << 1;
  else
    return morton_spread3(std::uint64_t(c[0])) | morton_spread3(std::uint64_t(c[1])) << 1 |
           morton_spread3(std::uint64_t(c[2])) << 2;
}

}  // namespace unisph
